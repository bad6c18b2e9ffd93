// DEPRECATED: the registry is its own component; include adastab/registry/registry.hpp
// and call adastab::default_registry<double>() (the old spellings below forward to it).
#pragma once
#include "adastab/registry/registry.hpp"
namespace adastab { namespace baseline { using adastab::default_registry; using adastab::register_baselines; } }
