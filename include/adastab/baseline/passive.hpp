// adastab/baseline/passive.hpp -- passive (constant) semi-active control, the
// first comparator of thesis Sec. 5.3 ("maximal constant control u0 = 1").
//
// Plant: the bilinear semi-active system of Eq. (3.69), in the representation
// LyapunovSwitching uses (control/lyapunov_switching.hpp), so that a scenario
// can swap the two:
//     x' = A x + sum_j u_j B_j x + B_z z,        u_j in [u_min_j, u_max_j],
// with every control in PHYSICAL units (u_min, u_max, u0). The passive law is
//     u(t) = u0 = const,
// i.e. the damper settings are frozen (Sec. 5.3: u0 = 1 = maximal damping in
// the normalised units of Eq. (5.59)). The best constant u0 -- the optimal
// passive control of Eqs. (3.88)-(3.96) -- is computed by
// baseline/optimal_passive.hpp; its result type OptimalPassiveResult is
// defined here so that Passive can be constructed from it without pulling
// NLopt / SuiteSparse into this header.
//
// Preconditions (constructor; each failure names the argument):
//   A square, non-empty, finite; B non-empty, each B_j n x n and finite; B_z
//   with n rows and finite; u_min, u_max of size m, finite, u_max > u_min
//   (DimensionError / InvalidArgument); u0 of size m, finite, within
//   [u_min, u_max] (InvalidArgument "u0"); with options.require_stable (the
//   default) A + sum_j u0_j B_j Hurwitz, Assumption 3.5 (NotWellPosedError
//   "u0"); options.parameter_size, options.disturbance_size >= 0.
// @throws adastab::DimensionError, InvalidArgument, NotWellPosedError as above;
//         NumericalError when the Schur form of A + sum u0_j B_j does not converge.
//
// Run time: update() returns u0 (no allocation). The inputs the controller is
// fed are ignored; options.parameter_size / disturbance_size declare how many
// disturbance parameters / samples it accepts (and ignores), so that it can be
// fed the same ControllerInput as the adaptive controller it is compared with
// (LyapunovSwitching reads model->parameter_count() parameters).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace baseline {

/// How an optimisation of baseline/optimal_passive.hpp ended.
enum class OptimisationStatus {
  Converged,              ///< a tolerance (xtol/ftol, or the random search's minimal step) was met
  MaxEvaluationsReached,  ///< the evaluation cap stopped the search (best point so far returned)
  RoundoffLimited,        ///< NLopt: roundoff prevented progress (best point so far returned)
  Failed,                 ///< NLopt reported a failure (best point so far returned)
};

/// Human-readable name (static storage).
const char* to_string(OptimisationStatus s) noexcept;

/// Result of optimal_passive() (baseline/optimal_passive.hpp).
template <typename Scalar>
struct OptimalPassiveResult {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Vector u0;             ///< optimal constant control, physical units (u_min <= u0 <= u_max)
  Vector u0_normalised;  ///< the same in [-1, 1]^m (Eq. 3.70)
  Scalar cost = std::numeric_limits<Scalar>::infinity();  ///< criterion F1 (3.89) or F2 (3.92) at u0
  int evaluations = 0;   ///< cost evaluations (Lyapunov solves) spent
  OptimisationStatus status = OptimisationStatus::Failed;
  int nlopt_code = 0;    ///< NLopt's nlopt_result code (0 for the random search)
  std::string message;   ///< what stopped the search
};

namespace detail {

/// Throws InvalidArgument naming `name` unless v >= 0 (passive.cpp).
void require_size_option(const char* name, Eigen::Index v);

}  // namespace detail

template <typename Scalar>
struct PassiveOptions {
  /// Check Assumption 3.5 (A + sum u0_j B_j Hurwitz). Off: any u0 in the box
  /// is accepted (e.g. to show that a constant control fails).
  bool require_stable = true;
  /// Disturbance parameters / samples the controller accepts and ignores.
  Eigen::Index parameter_size = 0;
  Eigen::Index disturbance_size = 0;
};

/// Passive semi-active control u = u0 (Sec. 5.3, comparative control 1).
template <typename Scalar>
class Passive final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;
  using Options = PassiveOptions<Scalar>;

  /// @param u0 constant control in PHYSICAL units, u_min <= u0 <= u_max.
  Passive(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
          const Vector& u_max, const Vector& u0, const Options& options = Options());

  /// The optimal passive control of optimal_passive() (its u0, physical units).
  Passive(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
          const Vector& u_max, const OptimalPassiveResult<Scalar>& optimum, const Options& options = Options());

  const char* name() const noexcept override;
  /// u0 in physical units and in [-1, 1]^m (Eq. 3.70).
  const Vector& base_control() const noexcept { return u0_; }
  const Vector& base_control_normalised() const noexcept { return u0h_; }

 protected:
  void compute_control(const Input&, Eigen::Ref<Vector> u) override;
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override;
  void do_reset() override;

 private:
  static Eigen::Index validated_n(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                  const Vector& u_min, const Vector& u_max, const Vector& u0,
                                  const Options& options);

  Vector u0_, u0h_, u_min_, u_max_;
};

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/passive_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template class Passive<double>;
}  // namespace baseline
}  // namespace adastab
