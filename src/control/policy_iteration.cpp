// The double instantiation of PolicyIteration (declared extern template in
// the header) and the double-only helpers of policy_iteration.hpp.
#include "adastab/control/policy_iteration.hpp"

namespace adastab {

const char* to_string(IntervalOutcome o) noexcept {
  switch (o) {
    case IntervalOutcome::None: return "none";
    case IntervalOutcome::Improved: return "improved";
    case IntervalOutcome::Converged: return "converged";
    case IntervalOutcome::Held: return "held";
    case IntervalOutcome::ChangeDetected: return "change detected";
    case IntervalOutcome::IllConditioned: return "ill-conditioned";
    case IntervalOutcome::StateBelowNoiseFloor: return "state below noise floor";
    case IntervalOutcome::NotPositiveDefinite: return "not positive definite";
    case IntervalOutcome::NonFiniteResult: return "non-finite result";
    case IntervalOutcome::Discarded: return "discarded";
  }
  return "unknown";
}

template class PolicyIteration<double>;

}  // namespace adastab
