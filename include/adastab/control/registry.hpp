// DEPRECATED: the registry is its own component; include adastab/registry/registry.hpp.
#pragma once
#include "adastab/registry/registry.hpp"
