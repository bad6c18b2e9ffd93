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
inline const char* to_string(OptimisationStatus s) noexcept {
  switch (s) {
    case OptimisationStatus::Converged: return "converged";
    case OptimisationStatus::MaxEvaluationsReached: return "max evaluations reached";
    case OptimisationStatus::RoundoffLimited: return "roundoff limited";
    case OptimisationStatus::Failed: return "failed";
  }
  return "unknown";
}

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

/// Checks the plant of Eq. (3.69) in LyapunovSwitching's representation.
template <typename Matrix, typename Vector>
void validate_semi_active_plant(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                const Vector& u_min, const Vector& u_max) {
  require_square("A", A);
  require_finite("A", A);
  const Eigen::Index n = A.rows();
  if (B.empty()) throw DimensionError("B", "must hold at least one control matrix B_j");
  for (std::size_t j = 0; j < B.size(); ++j) {
    const std::string nm = "B[" + std::to_string(j) + "]";
    require_size(nm.c_str(), B[j], n, n);
    require_finite(nm.c_str(), B[j]);
  }
  if (B_z.rows() != n) throw DimensionError("B_z", "must have n = " + std::to_string(n) + " rows");
  require_finite("B_z", B_z);
  const Eigen::Index m = static_cast<Eigen::Index>(B.size());
  require_size("u_min", u_min, m, 1);
  require_size("u_max", u_max, m, 1);
  require_finite("u_min", u_min);
  require_finite("u_max", u_max);
  if (!(u_max.array() > u_min.array()).all()) throw InvalidArgument("u_max", "must be > u_min componentwise");
}

/// A + sum_j u_j B_j.
template <typename Matrix, typename Vector>
Matrix closed_loop(const Matrix& A, const std::vector<Matrix>& B, const Vector& u) {
  Matrix A0 = A;
  for (std::size_t j = 0; j < B.size(); ++j) A0 += u(static_cast<Eigen::Index>(j)) * B[j];
  return A0;
}

/// Largest real part of the eigenvalues of a factored matrix.
template <typename Scalar>
Scalar spectral_abscissa(const linalg::RealSchurFactor<Scalar>& f) {
  Scalar re = -std::numeric_limits<Scalar>::infinity();
  for (Eigen::Index i = 0; i < f.eigenvalues().size(); ++i) re = std::max(re, f.eigenvalues()(i).real());
  return re;
}

/// Hurwitz test with LyapunovSwitching's scale-aware margin: max Re lambda <
/// -100 eps max(||M||_F, 1).
template <typename Scalar>
bool is_hurwitz(const linalg::RealSchurFactor<Scalar>& f, Scalar* abscissa = nullptr) {
  const Scalar re = spectral_abscissa(f);
  if (abscissa) *abscissa = re;
  const Scalar tol = Scalar(100) * std::numeric_limits<Scalar>::epsilon() * std::max(f.norm(), Scalar(1));
  return re < -tol;
}

/// Throws NotWellPosedError naming `name` unless A + sum u_j B_j is Hurwitz.
template <typename Matrix, typename Vector>
void require_stabilising(const char* name, const Matrix& A, const std::vector<Matrix>& B, const Vector& u) {
  using Scalar = typename Matrix::Scalar;
  const Matrix A0 = closed_loop(A, B, u);
  linalg::RealSchurFactor<Scalar> f(A0, "A + sum u0_j B_j");
  Scalar re;
  if (!is_hurwitz(f, &re)) {
    std::ostringstream msg;
    msg << "must make A + sum_j u_j B_j Hurwitz (Assumption 3.5); its largest real part is "
        << static_cast<double>(re);
    throw NotWellPosedError(name, msg.str());
  }
}

/// The zero-force control of a damper (clipped_lqr.hpp, skyhook.hpp): the
/// given one, <= u_min, or u_min.
template <typename Vector>
Vector zero_force_or_default(const Vector& given, const Vector& u_min) {
  if (given.size() == 0) return u_min;
  require_size("options.zero_force_control", given, u_min.size(), 1);
  require_finite("options.zero_force_control", given);
  if ((given.array() > u_min.array()).any())
    throw InvalidArgument("options.zero_force_control",
                          "must be <= u_min: a box reaching below the zero-force control would need an active "
                          "(energy-injecting) device");
  return given;
}

inline void require_size_option(const char* name, Eigen::Index v) {
  if (v < 0) throw InvalidArgument(name, "must be >= 0");
}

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
          const Vector& u_max, const Vector& u0, const Options& options = Options())
      : Base(validated_n(A, B, B_z, u_min, u_max, u0, options), static_cast<Eigen::Index>(B.size()),
             options.disturbance_size, options.parameter_size),
        u0_(u0),
        u_min_(u_min),
        u_max_(u_max) {
    u0h_ = ((Scalar(2) * u0_.array() - (u_max_ + u_min_).array()) / (u_max_ - u_min_).array()).matrix();
    this->mutable_diagnostics().phase = "passive";
  }

  /// The optimal passive control of optimal_passive() (its u0, physical units).
  Passive(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
          const Vector& u_max, const OptimalPassiveResult<Scalar>& optimum, const Options& options = Options())
      : Passive(A, B, B_z, u_min, u_max, optimum.u0, options) {}

  const char* name() const noexcept override { return "Passive"; }
  /// u0 in physical units and in [-1, 1]^m (Eq. 3.70).
  const Vector& base_control() const noexcept { return u0_; }
  const Vector& base_control_normalised() const noexcept { return u0h_; }

 protected:
  void compute_control(const Input&, Eigen::Ref<Vector> u) override { u = u0_; }
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override { u = u0_; }
  void do_reset() override { this->mutable_diagnostics().phase = "passive"; }

 private:
  static Eigen::Index validated_n(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                  const Vector& u_min, const Vector& u_max, const Vector& u0,
                                  const Options& options) {
    detail::validate_semi_active_plant(A, B, B_z, u_min, u_max);
    require_size("u0", u0, static_cast<Eigen::Index>(B.size()), 1);
    require_finite("u0", u0);
    if ((u0.array() < u_min.array()).any() || (u0.array() > u_max.array()).any())
      throw InvalidArgument("u0", "must satisfy u_min <= u0 <= u_max (u0 is in physical units)");
    detail::require_size_option("options.parameter_size", options.parameter_size);
    detail::require_size_option("options.disturbance_size", options.disturbance_size);
    if (options.require_stable) detail::require_stabilising("u0", A, B, u0);
    return A.rows();
  }

  Vector u0_, u0h_, u_min_, u_max_;
};

}  // namespace baseline
}  // namespace adastab
