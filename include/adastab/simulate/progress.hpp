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
#include <string>

namespace adastab {
namespace simulate {

/// True when stderr is attached to a terminal.
bool stderr_is_terminal() noexcept;

class ProgressReporter {
 public:
  /// Active only when `enabled` and stderr is a terminal.
  ProgressReporter(std::string label, long long total_steps, bool enabled = true);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  bool active() const noexcept { return active_; }

  /// Reports `done` of the total steps at simulated time t [s] (rate-limited).
  void update(long long done, double t) noexcept;

  /// Prints the final state and ends the line (idempotent).
  void finish(long long done = -1, double t = -1) noexcept;

 private:
  void print(long long done, double t) noexcept;

  std::string label_;
  long long total_;
  bool active_;
  bool printed_ = false;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace simulate
}  // namespace adastab
