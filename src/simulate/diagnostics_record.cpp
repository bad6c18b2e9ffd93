// The diagnostics record in double and the fallback shares
// (adastab/simulate/diagnostics_record.hpp): compiled once.
#include "adastab/simulate/diagnostics_record.hpp"

namespace adastab {
namespace simulate {

double FallbackShares::fallback_share() const noexcept {
  return updates > 0 ? static_cast<double>(fallback) / static_cast<double>(updates) : 0.0;
}

double FallbackShares::share(FallbackReason r) const noexcept {
  const int code = static_cast<int>(r);
  if (updates <= 0 || code < 0 || code >= fallback_reason_count) return 0.0;
  return static_cast<double>(by_reason[static_cast<std::size_t>(code)]) / static_cast<double>(updates);
}

template class DiagnosticsRecord<double>;

}  // namespace simulate
}  // namespace adastab
