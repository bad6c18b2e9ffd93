// The linalg solvers for float, compiled once for every test executable
// (declared extern in support/linalg_scalars.hpp).
#include "support/linalg_scalars.hpp"

ADASTAB_TEST_LINALG_SCALAR(template, float)
