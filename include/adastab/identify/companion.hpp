// adastab/identify/companion.hpp -- state-space realisation of an AR model.
//
// Thesis Eqs. (3.17)-(3.18): the AR model (3.10)
//     z(k+1) = theta_1 z(k) + theta_2 z(k-1) + ... + theta_n z(k-n+1)
// is realised in companion form
//     A_z = [ theta'           ]     C_z = e_1' = [1 0 ... 0],
//           [ I_{n-1}   0      ]     x_z0 = [z(t_i), z(t_{i-1}), ..., z(t_{i-n+1})]'
// (first row theta', identity on the sub-diagonal). The state is the n latest
// measurements, newest first, so no observer is needed (thesis, below (3.18)).
//
// The spectral radius of A_z is what the alpha shift (Sec. 3.3, Eqs. (3.37)ff)
// and the Lyapunov law (Sec. 3.4) consume. A_z is already upper Hessenberg, so
// the Hessenberg reduction is skipped and the real Schur QR iteration runs on
// A_z directly (CompanionSpectralRadius); it never allocates after
// construction, which the sliding identifier relies on.
//
// continuous_generator(A_z, h): the continuous-time interpretation of the
// discrete AR model, the real F with expm(F h) = A_z (principal logarithm).
// It exists and is unique only if no eigenvalue of A_z lies on the closed
// negative real axis (in particular A_z must be nonsingular, i.e. theta_n != 0);
// otherwise NotWellPosedError is thrown -- the caller keeps the discrete model.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace identify {

namespace detail {

template <typename Scalar>
using ArVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <typename Scalar>
using ArMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// A vector argument as a vector expression for Eigen::Ref<const ArVector>:
/// itself when it is a vector at compile time (bound without a copy, row
/// vectors included), else its column-major reshaping (as the bodies always
/// read it).
template <typename Derived>
decltype(auto) as_vector(const Eigen::MatrixBase<Derived>& v) {
  if constexpr (Derived::IsVectorAtCompileTime) {
    return v.derived();
  } else {
    return v.reshaped();
  }
}

/// The implementations behind the public templates below, on the Scalar type
/// (identify/companion_impl.hpp; the double instantiations are compiled once,
/// in src/identify/companion.cpp). Same preconditions and results.
template <typename Scalar>
ArMatrix<Scalar> companion_matrix(const Eigen::Ref<const ArVector<Scalar>>& theta);
template <typename Scalar>
ArVector<Scalar> companion_state(const Eigen::Ref<const ArVector<Scalar>>& z, Eigen::Index n);
template <typename Scalar>
Scalar ar_spectral_radius(const Eigen::Ref<const ArVector<Scalar>>& theta);
template <typename Scalar>
ArMatrix<Scalar> continuous_generator(const Eigen::Ref<const ArMatrix<Scalar>>& A, Scalar h);

}  // namespace detail

/// Companion matrix A_z of Eq. (3.18) (n = theta.size() >= 1).
/// @throws DimensionError if theta is empty; InvalidArgument if not finite.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, Eigen::Dynamic> companion_matrix(
    const Eigen::MatrixBase<Derived>& theta) {
  return detail::companion_matrix<typename Derived::Scalar>(detail::as_vector(theta));
}

/// Output row C_z = e_1' of Eq. (3.18).
/// @throws InvalidArgument if n < 1.
template <typename Scalar>
Eigen::Matrix<Scalar, 1, Eigen::Dynamic> companion_output(Eigen::Index n);

/// Initial state x_z0 of Eq. (3.18) from a window `z` stored oldest first:
/// [z_last, z_last-1, ..., z_last-n+1] (newest first).
/// @throws InvalidArgument if n < 1 or z has fewer than n samples.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1> companion_state(
    const Eigen::MatrixBase<Derived>& z, Eigen::Index n) {
  return detail::companion_state<typename Derived::Scalar>(detail::as_vector(z), n);
}

/// Spectral radius of an upper Hessenberg companion matrix without
/// allocation: one RealSchur per order, sized at construction.
template <typename Scalar>
class CompanionSpectralRadius {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  explicit CompanionSpectralRadius(Eigen::Index n_max);

  Eigen::Index max_order() const { return static_cast<Eigen::Index>(schur_.size()); }

  /// rho(A_z(theta)), theta.size() in [1, max_order()]. `exact` is set false
  /// when the QR iteration did not converge; the value is then the upper
  /// bound ||A_z||_inf = max(1, sum |theta_i|) (never NaN for finite theta).
  /// (A contiguous vector, e.g. a head() of a VectorX, is bound without a copy.)
  template <typename Derived>
  Scalar operator()(const Eigen::MatrixBase<Derived>& theta, bool* exact = nullptr) {
    return radius(detail::as_vector(theta), exact);
  }

 private:
  Scalar radius(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta, bool* exact);

  std::vector<Eigen::RealSchur<Matrix>> schur_;
  std::vector<Matrix> companion_;
};

/// Spectral radius of the companion matrix of theta (Eq. (3.18)): the largest
/// modulus of the roots of lambda^n - theta_1 lambda^(n-1) - ... - theta_n.
/// @throws DimensionError if theta is empty; InvalidArgument if not finite.
template <typename Derived>
typename Derived::Scalar ar_spectral_radius(const Eigen::MatrixBase<Derived>& theta) {
  return detail::ar_spectral_radius<typename Derived::Scalar>(detail::as_vector(theta));
}

/// Continuous generator F with expm(F h) = A (principal matrix logarithm
/// divided by h): the continuous-time reading of a discrete disturbance model
/// needed where Sec. 3.4 works in continuous time.
/// @throws DimensionError if A is not square/empty; InvalidArgument if A is
///   not finite or h is not finite and > 0; NotWellPosedError if A has an
///   eigenvalue on the closed negative real axis (zero included), where no
///   real principal logarithm exists.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, Eigen::Dynamic> continuous_generator(
    const Eigen::MatrixBase<Derived>& A, typename Derived::Scalar h) {
  return detail::continuous_generator<typename Derived::Scalar>(A, h);
}

}  // namespace identify
}  // namespace adastab

#include "adastab/identify/companion_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace identify {
extern template class CompanionSpectralRadius<double>;
extern template Eigen::Matrix<double, 1, Eigen::Dynamic> companion_output<double>(Eigen::Index);
namespace detail {
extern template Eigen::MatrixXd companion_matrix<double>(const Eigen::Ref<const Eigen::VectorXd>&);
extern template Eigen::VectorXd companion_state<double>(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Index);
extern template double ar_spectral_radius<double>(const Eigen::Ref<const Eigen::VectorXd>&);
extern template Eigen::MatrixXd continuous_generator<double>(const Eigen::Ref<const Eigen::MatrixXd>&, double);
}  // namespace detail
}  // namespace identify
}  // namespace adastab
