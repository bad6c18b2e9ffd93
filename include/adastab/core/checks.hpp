// adastab/core/checks.hpp -- argument checks shared by every public function.
//
// Each check throws an adastab::InvalidArgument (or DimensionError) whose
// message names the argument and the violated condition. Tolerances are
// scale-aware: relative to a norm of the argument, never absolute.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "adastab/core/error.hpp"

namespace adastab {
namespace detail {

template <typename Scalar>
Scalar default_tolerance() {
  // ~ 100 n eps is applied by callers; this is the per-unit roundoff factor.
  return Scalar(100) * std::numeric_limits<Scalar>::epsilon();
}

inline std::string dims(Eigen::Index r, Eigen::Index c) {
  std::ostringstream s;
  s << r << "x" << c;
  return s.str();
}

}  // namespace detail

/// Throws unless every entry of `m` is finite.
template <typename Derived>
void require_finite(const char* name, const Eigen::MatrixBase<Derived>& m) {
  if (!m.allFinite()) throw InvalidArgument(name, "must have finite entries (found NaN or Inf)");
}

/// Throws unless `m` is square (and non-empty when `allow_empty` is false).
template <typename Derived>
void require_square(const char* name, const Eigen::MatrixBase<Derived>& m, bool allow_empty = false) {
  if (m.rows() != m.cols())
    throw DimensionError(name, "must be square (is " + detail::dims(m.rows(), m.cols()) + ")");
  if (!allow_empty && m.rows() == 0) throw DimensionError(name, "must not be empty");
}

/// Throws unless `m` is rows x cols.
template <typename Derived>
void require_size(const char* name, const Eigen::MatrixBase<Derived>& m, Eigen::Index rows,
                  Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols)
    throw DimensionError(name, "must be " + detail::dims(rows, cols) + " (is " +
                                   detail::dims(m.rows(), m.cols()) + ")");
}

/// Throws unless `m` is symmetric: ||m - m'||_F <= rel_tol * ||m||_F (a zero
/// matrix is symmetric).
template <typename Derived>
void require_symmetric(const char* name, const Eigen::MatrixBase<Derived>& m,
                       typename Derived::RealScalar rel_tol =
                           std::sqrt(std::numeric_limits<typename Derived::RealScalar>::epsilon())) {
  using Real = typename Derived::RealScalar;
  require_square(name, m, true);
  const Real scale = m.norm();
  if ((m - m.transpose()).norm() > rel_tol * scale)
    throw InvalidArgument(name, "must be symmetric (||M - M'||_F / ||M||_F exceeds tolerance)");
}

namespace detail {
// The eigenvalue tests behind require_positive_semidefinite() and
// require_positive_definite(), on the Scalar type (core/checks_impl.hpp; the
// double instantiations are compiled once, in src/core/checks.cpp).
template <typename Real>
void check_positive_semidefinite(const char* name,
                                 const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& m,
                                 Real rel_tol);
template <typename Real>
void check_positive_definite(const char* name,
                             const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& m,
                             Real rel_tol);
}  // namespace detail

/// Throws unless the symmetric `m` is positive semidefinite: its smallest
/// eigenvalue may be negative only by `rel_tol * ||m||_2` (roundoff).
template <typename Derived>
void require_positive_semidefinite(
    const char* name, const Eigen::MatrixBase<Derived>& m,
    typename Derived::RealScalar rel_tol =
        std::sqrt(std::numeric_limits<typename Derived::RealScalar>::epsilon())) {
  using Real = typename Derived::RealScalar;
  detail::check_positive_semidefinite<Real>(name, m, rel_tol);
}

/// Throws unless the symmetric `m` is positive definite: its smallest
/// eigenvalue must exceed `rel_tol * ||m||_2` (a numerically singular weight
/// is rejected, not inverted).
template <typename Derived>
void require_positive_definite(
    const char* name, const Eigen::MatrixBase<Derived>& m,
    typename Derived::RealScalar rel_tol =
        Eigen::NumTraits<typename Derived::RealScalar>::epsilon() * 100) {
  using Real = typename Derived::RealScalar;
  detail::check_positive_definite<Real>(name, m, rel_tol);
}

/// Throws unless the scalar is finite and strictly positive.
template <typename Real>
void require_positive(const char* name, Real value) {
  if (!(std::isfinite(static_cast<double>(value)) && value > Real(0)))
    throw InvalidArgument(name, "must be finite and > 0");
}

}  // namespace adastab

#include "adastab/core/checks_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace detail {
extern template void check_positive_semidefinite<double>(const char*, const Eigen::Ref<const Eigen::MatrixXd>&,
                                                         double);
extern template void check_positive_definite<double>(const char*, const Eigen::Ref<const Eigen::MatrixXd>&,
                                                     double);
}  // namespace detail
}  // namespace adastab
