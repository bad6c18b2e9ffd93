// Shared by the simulation tests: the loop's options for a run of length T at
// sample time h, without the progress line (ctest output is not a terminal
// anyway, but a developer running a test binary by hand should not see one).
#pragma once

#include "adastab/simulate/loop.hpp"

namespace adastab::test {

inline simulate::LoopOptions<double> loop_options(double h, double T) {
  simulate::LoopOptions<double> o;
  o.sample_time = h;
  o.end_time = T;
  o.show_progress = false;
  return o;
}

}  // namespace adastab::test
