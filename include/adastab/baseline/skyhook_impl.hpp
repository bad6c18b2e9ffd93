#pragma once
// adastab/baseline/skyhook_impl.hpp -- bodies of skyhook.hpp's Skyhook members.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "adastab/baseline/passive.hpp"
#include "adastab/baseline/skyhook.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace baseline {

template <typename Scalar>
Skyhook<Scalar>::Skyhook(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
                         const Vector& u_max, const Matrix& S_abs, const Matrix& S_rel, const Options& options)
    : Base(validated_n(A, B, B_z, u_min, u_max, S_abs, S_rel, options), static_cast<Eigen::Index>(B.size()),
           options.disturbance_size, options.parameter_size),
      opt_(options),
      u_min_(u_min),
      u_max_(u_max),
      S_abs_(S_abs),
      S_rel_(S_rel) {
  u0_ = detail::zero_force_or_default(options.zero_force_control, u_min);
  const Eigen::Index m = u_min.size();
  for (Eigen::Index j = 0; j < m; ++j) check_rel_row(B[static_cast<std::size_t>(j)], j);
  gain_ = options.mode == SkyhookMode::Continuous ? options.gain : Vector::Zero(m);
  va_ = Vector::Zero(m);
  vr_ = Vector::Zero(m);
  do_reset();
}

template <typename Scalar>
const char* Skyhook<Scalar>::name() const noexcept {
  return "Skyhook";
}

template <typename Scalar>
void Skyhook<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  va_.noalias() = S_abs_ * in.state;
  vr_.noalias() = S_rel_ * in.state;
  for (Eigen::Index j = 0; j < this->input_size(); ++j) {
    const Scalar p = va_(j) * vr_(j);
    Scalar uj = u_min_(j);
    if (p > Scalar(0)) {
      uj = opt_.mode == SkyhookMode::OnOff
               ? u_max_(j)
               : std::min(std::max(u0_(j) + gain_(j) * (va_(j) / vr_(j)), u_min_(j)), u_max_(j));
    }
    u(j) = uj;
  }
}

template <typename Scalar>
void Skyhook<Scalar>::fallback_control(const Input&, Eigen::Ref<Vector> u) {
  u = u_min_;
}

template <typename Scalar>
void Skyhook<Scalar>::do_reset() {
  this->mutable_diagnostics().phase = "skyhook";
}

template <typename Scalar>
Eigen::Index Skyhook<Scalar>::validated_n(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                          const Vector& u_min, const Vector& u_max, const Matrix& S_abs,
                                          const Matrix& S_rel, const Options& o) {
  detail::validate_semi_active_plant(A, B, B_z, u_min, u_max);
  const Eigen::Index n = A.rows(), m = static_cast<Eigen::Index>(B.size());
  require_size("S_abs", S_abs, m, n);
  require_finite("S_abs", S_abs);
  require_size("S_rel", S_rel, m, n);
  require_finite("S_rel", S_rel);
  for (Eigen::Index j = 0; j < m; ++j) {
    if (!(S_abs.row(j).norm() > Scalar(0))) throw InvalidArgument("S_abs", "must have non-zero rows");
    if (!(S_rel.row(j).norm() > Scalar(0))) throw InvalidArgument("S_rel", "must have non-zero rows");
  }
  if (o.mode == SkyhookMode::Continuous) {
    require_size("options.gain", o.gain, m, 1);
    require_finite("options.gain", o.gain);
    if ((o.gain.array() < Scalar(0)).any()) throw InvalidArgument("options.gain", "must be >= 0");
  }
  if (!(std::isfinite(static_cast<double>(o.rank_tolerance)) && o.rank_tolerance >= Scalar(0)))
    throw InvalidArgument("options.rank_tolerance", "must be finite and >= 0");
  detail::require_size_option("options.parameter_size", o.parameter_size);
  detail::require_size_option("options.disturbance_size", o.disturbance_size);
  return n;
}

template <typename Scalar>
void Skyhook<Scalar>::check_rel_row(const Matrix& Bj, Eigen::Index j) const {
  const Scalar nb = Bj.norm();
  if (!(nb > Scalar(0))) return;  // a zero B_j has no velocity to compare with
  Eigen::JacobiSVD<Matrix> svd(Bj, Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (sv.size() > 1 && sv(1) > opt_.rank_tolerance * sv(0)) return;  // not rank one: no check
  const Vector y = svd.matrixV().col(0);
  const Vector s = S_rel_.row(j).transpose();
  const Scalar c = std::abs(y.dot(s)) / s.norm();
  if (!(c >= Scalar(1) - opt_.rank_tolerance))
    throw NotWellPosedError("S_rel", "row " + std::to_string(j) +
                                         " must be parallel to the damper's velocity y_j of B_j = b_j y_j' "
                                         "(|cos angle| = " +
                                         std::to_string(static_cast<double>(c)) + ")");
}

}  // namespace baseline
}  // namespace adastab
