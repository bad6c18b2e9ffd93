// adastab/simulate/progress.hpp -- progress of a long run on stderr, only
// when stderr is a terminal (never in logs, pipes or ctest output).
//
// One line, rewritten in place with '\r' at most 4 times per second:
//     <label>: 42% (t = 2.10 s)
// finish() (also called by the destructor) ends the line. update() performs
// no heap allocation (std::fprintf on a stack buffer), so it may be called in
// an allocation-free stepping loop.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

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

/// True when stderr is attached to a terminal.
inline bool stderr_is_terminal() noexcept { return ADASTAB_ISATTY(ADASTAB_FILENO(stderr)) != 0; }

class ProgressReporter {
 public:
  /// Active only when `enabled` and stderr is a terminal.
  ProgressReporter(std::string label, long long total_steps, bool enabled = true)
      : label_(std::move(label)), total_(total_steps > 0 ? total_steps : 1),
        active_(enabled && stderr_is_terminal()), last_(std::chrono::steady_clock::now()) {}
  ~ProgressReporter() { finish(); }
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  bool active() const noexcept { return active_; }

  /// Reports `done` of the total steps at simulated time t [s] (rate-limited).
  void update(long long done, double t) noexcept {
    if (!active_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    print(done, t);
  }

  /// Prints the final state and ends the line (idempotent).
  void finish(long long done = -1, double t = -1) noexcept {
    if (!active_ || finished_) return;
    if (done >= 0) print(done, t);
    if (printed_) std::fputc('\n', stderr);
    finished_ = true;
  }

 private:
  void print(long long done, double t) noexcept {
    const double pct = 100.0 * static_cast<double>(done) / static_cast<double>(total_);
    std::fprintf(stderr, "\r%s: %3.0f%% (t = %.2f s)", label_.c_str(), pct, t);
    std::fflush(stderr);
    printed_ = true;
  }

  std::string label_;
  long long total_;
  bool active_;
  bool printed_ = false;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace simulate
}  // namespace adastab

#undef ADASTAB_ISATTY
#undef ADASTAB_FILENO
