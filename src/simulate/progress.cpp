// Progress on stderr when it is a terminal (adastab/simulate/progress.hpp).
#include "adastab/simulate/progress.hpp"

#include <cstdio>
#include <utility>

#if defined(_WIN32)
#include <io.h>
#define ADASTAB_ISATTY _isatty
#define ADASTAB_FILENO _fileno
#else
#include <unistd.h>
#define ADASTAB_ISATTY isatty
#define ADASTAB_FILENO fileno
#endif

namespace adastab {
namespace simulate {

bool stderr_is_terminal() noexcept { return ADASTAB_ISATTY(ADASTAB_FILENO(stderr)) != 0; }

ProgressReporter::ProgressReporter(std::string label, long long total_steps, bool enabled)
    : label_(std::move(label)), total_(total_steps > 0 ? total_steps : 1),
      active_(enabled && stderr_is_terminal()), last_(std::chrono::steady_clock::now()) {}

ProgressReporter::~ProgressReporter() { finish(); }

void ProgressReporter::update(long long done, double t) noexcept {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  print(done, t);
}

void ProgressReporter::finish(long long done, double t) noexcept {
  if (!active_ || finished_) return;
  if (done >= 0) print(done, t);
  if (printed_) std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressReporter::print(long long done, double t) noexcept {
  const double pct = 100.0 * static_cast<double>(done) / static_cast<double>(total_);
  std::fprintf(stderr, "\r%s: %3.0f%% (t = %.2f s)", label_.c_str(), pct, t);
  std::fflush(stderr);
  printed_ = true;
}

}  // namespace simulate
}  // namespace adastab

#undef ADASTAB_ISATTY
#undef ADASTAB_FILENO
