// The sampled-data loop in double (adastab/simulate/loop.hpp): compiled once.
#include "adastab/simulate/loop.hpp"

namespace adastab {
namespace simulate {

const char* to_string(SimulationStatus s) noexcept {
  switch (s) {
    case SimulationStatus::Completed: return "completed";
    case SimulationStatus::Diverged: return "diverged";
    case SimulationStatus::NonFiniteState: return "non-finite state";
    case SimulationStatus::IntegratorFailed: return "integrator failed";
    case SimulationStatus::PlantFailed: return "plant failed";
    case SimulationStatus::ControllerFailed: return "controller failed";
    case SimulationStatus::CallbackFailed: return "callback failed";
  }
  return "unknown";
}

template class SampledDataLoop<double>;
template SimulationResult<double> simulate<double>(Plant<double>&, AdaptiveController<double>&,
                                                   const LoopOptions<double>&);

}  // namespace simulate
}  // namespace adastab
