#pragma once
// adastab/baseline/passive_impl.hpp -- bodies of passive.hpp's Passive and semi-active helpers.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/baseline/passive.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/linalg/schur.hpp"

namespace adastab {
namespace baseline {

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

}  // namespace detail

template <typename Scalar>
Passive<Scalar>::Passive(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
                         const Vector& u_max, const Vector& u0, const Options& options)
    : Base(validated_n(A, B, B_z, u_min, u_max, u0, options), static_cast<Eigen::Index>(B.size()),
           options.disturbance_size, options.parameter_size),
      u0_(u0),
      u_min_(u_min),
      u_max_(u_max) {
  u0h_ = ((Scalar(2) * u0_.array() - (u_max_ + u_min_).array()) / (u_max_ - u_min_).array()).matrix();
  this->mutable_diagnostics().phase = "passive";
}

template <typename Scalar>
Passive<Scalar>::Passive(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
                         const Vector& u_max, const OptimalPassiveResult<Scalar>& optimum, const Options& options)
    : Passive(A, B, B_z, u_min, u_max, optimum.u0, options) {}

template <typename Scalar>
const char* Passive<Scalar>::name() const noexcept {
  return "Passive";
}

template <typename Scalar>
void Passive<Scalar>::compute_control(const Input&, Eigen::Ref<Vector> u) {
  u = u0_;
}

template <typename Scalar>
void Passive<Scalar>::fallback_control(const Input&, Eigen::Ref<Vector> u) {
  u = u0_;
}

template <typename Scalar>
void Passive<Scalar>::do_reset() {
  this->mutable_diagnostics().phase = "passive";
}

template <typename Scalar>
Eigen::Index Passive<Scalar>::validated_n(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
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

}  // namespace baseline
}  // namespace adastab
