#pragma once
// adastab/tune/effort_matching_impl.hpp -- the bodies of the effort-matched tuning (bisection in
// log(rho), Sec. 5.2 / Table 5.6) and of ControlEffortL2 (see effort_matching.hpp).

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/tune/effort_matching.hpp"

namespace adastab {
namespace tune {

namespace effort_detail {
template <typename Scalar>
std::string fmt(Scalar v) {
  std::ostringstream s;
  s.precision(6);
  s << static_cast<long double>(v);
  return s.str();
}

template <typename Scalar>
EffortMatchingResult<Scalar> match_effort(const std::function<Scalar(Scalar)>& effort, Scalar target,
                                          const EffortMatchingOptions<Scalar>& options) {
  using std::abs;
  using std::exp;
  using std::isfinite;
  using std::log;
  const auto finite = [](Scalar v) { return std::isfinite(static_cast<long double>(v)); };
  if (!(finite(target) && target > Scalar(0))) throw InvalidArgument("target", "must be finite and > 0");
  if (!(finite(options.rho_initial) && options.rho_initial > Scalar(0)))
    throw InvalidArgument("options.rho_initial", "must be finite and > 0");
  if (!(finite(options.bracket_factor) && options.bracket_factor > Scalar(1)))
    throw InvalidArgument("options.bracket_factor", "must be finite and > 1");
  if (options.max_bracket_expansions < 0)
    throw InvalidArgument("options.max_bracket_expansions", "must be >= 0");
  if (!(finite(options.relative_tolerance) && options.relative_tolerance > Scalar(0) &&
        options.relative_tolerance < Scalar(1)))
    throw InvalidArgument("options.relative_tolerance", "must be finite and in (0, 1)");
  if (options.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");

  EffortMatchingResult<Scalar> r;
  r.target = target;
  const Scalar tol = options.relative_tolerance * target;
  Scalar best_rho = Scalar(0), best_e = Scalar(0), best_err = std::numeric_limits<Scalar>::infinity();
  auto eval = [&](Scalar rho) {
    const Scalar e = static_cast<Scalar>(effort(rho));
    ++r.evaluations;
    if (!(finite(e) && e >= Scalar(0)))
      throw NumericalError("match_effort: effort(rho) is not a finite value >= 0 at rho = " +
                           effort_detail::fmt(rho) + " (got " + effort_detail::fmt(e) + ")");
    if (abs(e - target) < best_err) {
      best_err = abs(e - target);
      best_rho = rho;
      best_e = e;
    }
    return e;
  };
  auto finish = [&](bool converged, Scalar lo, Scalar hi) {
    r.rho = best_rho;
    r.effort = best_e;
    r.converged = converged;
    r.bracket = {lo, hi};
    return r;
  };

  // 1-2. First point and bracket.
  Scalar lo = options.rho_initial, hi = options.rho_initial;
  const Scalar e0 = eval(lo);
  if (abs(e0 - target) <= tol) return finish(true, lo, hi);
  const bool up = e0 > target;  // too much effort: increase rho
  bool bracketed = false;
  Scalar rho = lo;
  for (int i = 0; i < options.max_bracket_expansions; ++i) {
    const Scalar next = up ? rho * options.bracket_factor : rho / options.bracket_factor;
    if (!(finite(next) && next > Scalar(0))) break;
    const Scalar e = eval(next);
    ++r.expansions;
    if (up) {
      lo = rho;
      hi = next;
    } else {
      hi = rho;
      lo = next;
    }
    if (abs(e - target) <= tol) return finish(true, lo, hi);
    if (up ? e < target : e > target) {
      bracketed = true;
      break;
    }
    rho = next;
  }
  if (!bracketed)
    throw NumericalError(std::string("match_effort: target effort ") + effort_detail::fmt(target) +
                             " not bracketed: effort(rho) stays " + (up ? "above" : "below") +
                             " it for rho " + (up ? "up to " : "down to ") + effort_detail::fmt(rho) +
                             " (last effort " + effort_detail::fmt(best_e) + ", " +
                             std::to_string(r.expansions) + " expansions by " +
                             effort_detail::fmt(options.bracket_factor) + ")",
                         -1.0, r.expansions);

  // 3. Bisection in log(rho).
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  for (int it = 0; it < options.max_iterations; ++it) {
    if (!(hi > lo * (Scalar(1) + Scalar(4) * eps))) break;  // collapsed: the effort jumps across the target
    const Scalar mid = exp((log(lo) + log(hi)) / Scalar(2));
    const Scalar e = eval(mid);
    ++r.iterations;
    if (abs(e - target) <= tol) return finish(true, mid, mid);
    if (e > target) lo = mid;
    else hi = mid;
  }
  return finish(false, lo, hi);
}

}  // namespace effort_detail

template <typename Scalar>
ControlEffortL2<Scalar>::ControlEffortL2(Scalar h) : h_(h) {
  require_positive("h", h);
}

template <typename Scalar>
void ControlEffortL2<Scalar>::reset() noexcept {
  sum_ = Scalar(0);
  count_ = 0;
}

}  // namespace tune
}  // namespace adastab
