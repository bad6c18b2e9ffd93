#pragma once
// The bodies of the eigenvalue-based argument checks of core/checks.hpp.
#include "adastab/core/checks.hpp"

namespace adastab {
namespace detail {

template <typename Real>
void check_positive_semidefinite(const char* name,
                                 const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& m,
                                 Real rel_tol) {
  using Mat = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  require_symmetric(name, m);
  if (m.rows() == 0) return;
  const Mat s = (m + m.transpose()) / Real(2);
  Eigen::SelfAdjointEigenSolver<Mat> es(s, Eigen::EigenvaluesOnly);
  const Real lmax = es.eigenvalues().cwiseAbs().maxCoeff();
  if (es.eigenvalues().minCoeff() < -rel_tol * lmax) {
    std::ostringstream msg;
    msg << "must be positive semidefinite (smallest eigenvalue " << es.eigenvalues().minCoeff()
        << ", largest magnitude " << lmax << ")";
    throw InvalidArgument(name, msg.str());
  }
}

template <typename Real>
void check_positive_definite(const char* name,
                             const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& m,
                             Real rel_tol) {
  using Mat = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  require_symmetric(name, m);
  if (m.rows() == 0) throw DimensionError(name, "must not be empty");
  const Mat s = (m + m.transpose()) / Real(2);
  Eigen::SelfAdjointEigenSolver<Mat> es(s, Eigen::EigenvaluesOnly);
  const Real lmax = es.eigenvalues().cwiseAbs().maxCoeff();
  if (!(es.eigenvalues().minCoeff() > rel_tol * lmax)) {
    std::ostringstream msg;
    msg << "must be positive definite (smallest eigenvalue " << es.eigenvalues().minCoeff()
        << ", largest " << lmax << ")";
    throw InvalidArgument(name, msg.str());
  }
}

}  // namespace detail
}  // namespace adastab
