// The double instantiation of baseline/passive.hpp (declared extern there)
// and its non-template code.
#include "adastab/baseline/passive.hpp"

namespace adastab {
namespace baseline {

/// Human-readable name (static storage).
const char* to_string(OptimisationStatus s) noexcept {
  switch (s) {
    case OptimisationStatus::Converged: return "converged";
    case OptimisationStatus::MaxEvaluationsReached: return "max evaluations reached";
    case OptimisationStatus::RoundoffLimited: return "roundoff limited";
    case OptimisationStatus::Failed: return "failed";
  }
  return "unknown";
}

namespace detail {

void require_size_option(const char* name, Eigen::Index v) {
  if (v < 0) throw InvalidArgument(name, "must be >= 0");
}

}  // namespace detail

template class Passive<double>;

}  // namespace baseline
}  // namespace adastab
