// The double instantiation of AdaptiveController (declared extern template in
// the header) and the double-only helpers of adaptive_controller.hpp.
#include "adastab/control/adaptive_controller.hpp"

namespace adastab {

const char* to_string(FallbackReason r) noexcept {
  switch (r) {
    case FallbackReason::None: return "none";
    case FallbackReason::IdentificationNotReady: return "identification not ready";
    case FallbackReason::NoDisturbanceModel: return "no disturbance model";
    case FallbackReason::SolverFailed: return "solver failed";
    case FallbackReason::NonFiniteInput: return "non-finite input";
    case FallbackReason::NonFiniteDisturbance: return "non-finite disturbance or parameter sample";
    case FallbackReason::NonFiniteControl: return "non-finite control";
    case FallbackReason::ExcitationTooLow: return "excitation too low";
    case FallbackReason::AssumptionViolated: return "assumption violated";
    case FallbackReason::DestabilisingGain: return "shifted gain destabilising";
    case FallbackReason::AlphaBelowMinimum: return "required alpha below alpha_min";
  }
  return "unknown";
}

const char* to_key(FallbackReason r) noexcept {
  switch (r) {
    case FallbackReason::None: return "none";
    case FallbackReason::IdentificationNotReady: return "identification_not_ready";
    case FallbackReason::NoDisturbanceModel: return "no_disturbance_model";
    case FallbackReason::SolverFailed: return "solver_failed";
    case FallbackReason::NonFiniteInput: return "non_finite_input";
    case FallbackReason::NonFiniteDisturbance: return "non_finite_disturbance";
    case FallbackReason::NonFiniteControl: return "non_finite_control";
    case FallbackReason::ExcitationTooLow: return "excitation_too_low";
    case FallbackReason::AssumptionViolated: return "assumption_violated";
    case FallbackReason::DestabilisingGain: return "destabilising_gain";
    case FallbackReason::AlphaBelowMinimum: return "alpha_below_minimum";
  }
  return "unknown";
}

template class AdaptiveController<double>;

}  // namespace adastab
