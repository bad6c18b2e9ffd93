// adastab/tune/effort_matching.hpp -- effort-matched tuning of a comparator
// (thesis Sec. 5.2, Table 5.6; docs/interpretations.md#effort-matching).
//
// The thesis tunes the comparators' R (LQG, H-infinity) "such that the control
// expenditure measured as ||u(t)||_2 is equivalent for each controller"
// (Sec. 5.2, before Eq. (5.54)), and lists the resulting R in Table 5.6. Here
// that is computed, not hard-coded: with R = rho R0 and a caller-supplied
// effort(rho) (e.g. a closed-loop simulation of the design with weight rho R0
// returning control_effort_l2 of its control), match_effort() finds rho with
//     |effort(rho) - target| <= relative_tolerance * target.
//
// Algorithm: bisection in log(rho).
//  1. e0 = effort(rho_initial); if it already matches, done.
//  2. Bracket: effort is assumed DECREASING in rho (a larger control weight
//     spends less). If e0 > target, rho is multiplied by bracket_factor until
//     effort(rho) < target; if e0 < target, divided until effort(rho) > target;
//     at most max_bracket_expansions steps, else NumericalError (the target
//     is outside the range the design can reach, e.g. below the effort of the
//     minimum-energy stabilising law that an unstable plant needs however
//     large rho is). A bracket endpoint that already matches ends the search.
//  3. Bisection of [rho_lo, rho_hi] (effort(rho_lo) > target > effort(rho_hi))
//     at the geometric midpoint until the effort matches (converged = true),
//     max_iterations is reached, or the bracket has collapsed to a few ulps
//     (an effort that jumps across the target, e.g. a discontinuity from
//     saturation switching): then converged = false and the best evaluated
//     point is returned with the final bracket. Only the sign of
//     effort - target is used, so any effort that crosses the target once
//     works; a non-monotone effort may give one of several crossings.
// Cost: 1 + expansions + bisection steps evaluations; with relative_tolerance
// 1e-3 and a one-decade bracket typically 10-15 simulations.
//
// control_effort_l2(U, h) = sqrt(h sum_i u_i' u_i): the exact L2 norm
// (int ||u(t)||^2 dt)^(1/2) of the zero-order-held signal u(t) = u_i on
// [t_i, t_i + h) (columns of U are the samples u_i). ControlEffortL2
// accumulates the same online without storing the samples.
//
// Preconditions: target finite > 0 ("target"); options.rho_initial finite
// > 0; options.bracket_factor finite > 1; options.max_bracket_expansions
// >= 0; options.relative_tolerance finite in (0, 1); options.max_iterations
// >= 1 (InvalidArgument naming the option). effort(rho) must return a finite
// value >= 0 (else NumericalError naming rho). h finite > 0 and finite
// samples for control_effort_l2 ("h", "u_samples").
// @throws adastab::InvalidArgument  bad arguments / options.
// @throws adastab::NumericalError   target not bracketed within the cap, or a
//                                   non-finite / negative effort.
// Exceptions thrown by effort() propagate unchanged.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace tune {

template <typename Scalar>
struct EffortMatchingOptions {
  /// First multiplier tried.
  Scalar rho_initial = Scalar(1);
  /// Bracket expansion step (rho *= or /= factor), > 1.
  Scalar bracket_factor = Scalar(10);
  /// Cap on the expansion steps (>= 0).
  int max_bracket_expansions = 30;
  /// Match criterion |effort - target| <= relative_tolerance * target, (0, 1).
  Scalar relative_tolerance = Scalar(1e-3);
  /// Cap on the bisection steps (>= 1).
  int max_iterations = 100;
};

template <typename Scalar>
struct EffortMatchingResult {
  Scalar rho = Scalar(0);     ///< the multiplier found (best point when not converged)
  Scalar effort = Scalar(0);  ///< effort(rho)
  Scalar target = Scalar(0);
  int iterations = 0;         ///< bisection steps
  int expansions = 0;         ///< bracket expansion steps
  int evaluations = 0;        ///< calls of effort()
  bool converged = false;     ///< |effort - target| <= relative_tolerance * target
  /// Final bracket (rho_lo, rho_hi), effort(rho_lo) >= target >= effort(rho_hi);
  /// (rho, rho) when the first evaluation already matched.
  std::pair<Scalar, Scalar> bracket{Scalar(0), Scalar(0)};
};

namespace effort_detail {
/// The implementation behind match_effort on the Scalar type, with the effort
/// type-erased (tune/effort_matching_impl.hpp; the double instantiation is
/// compiled once, in src/tune/effort_matching.cpp). Same preconditions and result.
template <typename Scalar>
EffortMatchingResult<Scalar> match_effort(const std::function<Scalar(Scalar)>& effort, Scalar target,
                                          const EffortMatchingOptions<Scalar>& options);
}  // namespace effort_detail

/// Finds rho with effort(rho) = target within the relative tolerance (see
/// the header comment). `effort` is called as effort(Scalar rho) -> Scalar.
template <typename Scalar, typename Effort>
EffortMatchingResult<Scalar> match_effort(Effort&& effort, Scalar target,
                                          const EffortMatchingOptions<Scalar>& options = {}) {
  const std::function<Scalar(Scalar)> f = [&effort](Scalar rho) { return static_cast<Scalar>(effort(rho)); };
  return effort_detail::match_effort<Scalar>(f, target, options);
}

/// sqrt(h sum_i u_i' u_i): exact L2 norm of the zero-order-held signal whose
/// samples are the COLUMNS of u_samples (m x N). @throws InvalidArgument.
template <typename Derived>
typename Derived::Scalar control_effort_l2(const Eigen::MatrixBase<Derived>& u_samples,
                                           typename Derived::Scalar h) {
  using Scalar = typename Derived::Scalar;
  require_positive("h", h);
  require_finite("u_samples", u_samples);
  return std::sqrt(h) * (u_samples.size() == 0 ? Scalar(0) : Scalar(u_samples.norm()));
}

/// The same for a list of samples. @throws InvalidArgument.
template <typename Scalar, int Rows, int Opts, int MaxRows>
Scalar control_effort_l2(const std::vector<Eigen::Matrix<Scalar, Rows, 1, Opts, MaxRows, 1>>& u_samples,
                         Scalar h) {
  require_positive("h", h);
  Scalar s(0);
  for (const auto& u : u_samples) {
    require_finite("u_samples", u);
    s += u.squaredNorm();
  }
  return std::sqrt(h * s);
}

/// Online accumulation of control_effort_l2 (no storage, no allocation).
template <typename Scalar>
class ControlEffortL2 {
 public:
  /// @throws InvalidArgument when h is not finite and > 0.
  explicit ControlEffortL2(Scalar h);
  /// Adds one held sample. @throws InvalidArgument on a non-finite sample.
  template <typename Derived>
  void add(const Eigen::MatrixBase<Derived>& u) {
    require_finite("u", u);
    sum_ += u.squaredNorm();
    ++count_;
  }
  Scalar value() const { return std::sqrt(h_ * sum_); }
  long long samples() const noexcept { return count_; }
  void reset() noexcept;

 private:
  Scalar h_;
  Scalar sum_ = Scalar(0);
  long long count_ = 0;
};

}  // namespace tune
}  // namespace adastab

#include "adastab/tune/effort_matching_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace tune {
extern template class ControlEffortL2<double>;
namespace effort_detail {
extern template EffortMatchingResult<double> match_effort<double>(const std::function<double(double)>&, double,
                                                                  const EffortMatchingOptions<double>&);
}  // namespace effort_detail
}  // namespace tune
}  // namespace adastab
