// adastab/discretize/zoh.hpp -- zero-order-hold discretisation (thesis Eq. (3.22))
// and the exact discretisation of a continuous quadratic cost, both by one
// block matrix exponential (Van Loan 1978).
//
// Equations solved
// ----------------
//  * zoh(A, B, h), zoh(A, B, Bz, h): for x' = A x + B u + Bz z with u, z held
//    constant over [kh, (k+1)h), Eq. (3.21)-(3.22):
//        Ad  = e^{A h},
//        Bd  = (int_0^h e^{A t} dt) B,
//        Bzd = (int_0^h e^{A t} dt) Bz.
//  * zoh_cost(A, B, Q, R, h), zoh_cost(A, B, Q, R, N, h): the cost of one sample
//    with u held constant,
//        int_0^h (x'Q x + 2 x'N u + u'R u) dt = [x_k; u_k]' [[Qd, Nd], [Nd', Rd]] [x_k; u_k],
//    i.e. with F = [[A, B], [0, 0]] and W = [[Q, N], [N', R]],
//        Wd = int_0^h e^{F't} W e^{F t} dt.
//
// Algorithm
// ---------
//  C. F. Van Loan, "Computing integrals involving the matrix exponential",
//  IEEE Trans. Automatic Control 23(3):395-404, 1978:
//    expm(h [[A, B, Bz], [0, 0, 0], [0, 0, 0]]) = [[Ad, Bd, Bzd], [0, I, 0], [0, 0, I]],
//    expm(h [[-F', W], [0, F]])                 = [[*, G12], [0, G22]],
//        G22 = e^{F h} = [[Ad, Bd], [0, I]],  Wd = G22' G12 (then symmetrised).
//  The exponential is Eigen's scaling-and-squaring Pade method
//  (unsupported/Eigen/MatrixFunctions, Higham 2005). A^-1 is never formed, so
//  a singular A (rigid-body modes, integrators) is handled exactly.
//
//  Balancing: Eigen chooses the number of squarings from the 1-norm of the
//  whole block matrix, and its error is relative to that norm. Two
//  similarity transformations by exact powers of two (no rounding error when
//  undone) keep the norm honest:
//   1. the STATE is balanced first (linalg/balance.hpp, Osborne / xGEBAL
//      with the rows of B and the columns of Q): a model in mixed units, such
//      as the building of Sec. 5.2 with forces in N (entries of A from 1 to
//      5.8e9), otherwise loses the small entries of Ad, Bd (measured before
//      this step: 3 % error in the displacement rows of Bd at h = 1e-4 s);
//      exp(h D^-1 A D) = D^-1 e^{A h} D;
//   2. the input columns (and W) are scaled so that their norm does not
//      exceed that of h A (an input matrix much larger than A would cause
//      needless squarings, "overscaling").
//
//  Accuracy / limits: the block exponential is backward stable in the sense of
//  the Pade method. For the cost, G12 contains e^{-A' h}; for a very stiff A
//  (||A h|| >> 1 with strongly damped modes) e^{-A'h} grows like e^{|lambda| h}
//  and Wd = G22' G12 loses relative accuracy through cancellation. This does
//  not arise for structural models sampled at the usual rates (||A h|| = O(1)).
//
// Preconditions (checked; argument names as in the signatures)
// ------------------------------------------------------------
//  h finite and > 0; A square, non-empty; B (and Bz) with A.rows() rows (zero
//  columns are allowed); Q n x n, R m x m, N n x m; every entry finite; Q and
//  R symmetric (relative tolerance sqrt(eps) in the Frobenius norm, see
//  core/checks.hpp). Definiteness of Q, R is not required for the
//  discretisation (Wd inherits the inertia of W where W is semidefinite).
//
// @throws adastab::DimensionError   A not square / empty, non-conforming B, Bz, Q, R, N.
// @throws adastab::InvalidArgument  h not finite or <= 0, a non-finite entry,
//                                   Q or R not symmetric.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <type_traits>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace discretize {

/// Result of zoh(): x(k+1) = Ad x(k) + Bd u(k) + Bzd z(k). Bzd is empty
/// (n x 0) when no disturbance input was given.
template <typename Scalar>
struct ZohResult {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix Ad;
  Matrix Bd;
  Matrix Bzd;
};

/// Result of zoh_cost(): the discrete model and the exactly discretised cost
/// sum_k x'Qd x + 2 x'Nd u + u'Rd u (Qd, Rd symmetric).
template <typename Scalar>
struct ZohCostResult {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix Ad;
  Matrix Bd;
  Matrix Qd;
  Matrix Nd;
  Matrix Rd;
};

namespace detail {

template <typename Scalar>
using DynMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// Power of two p = 2^e (e <= 0) such that p * value <= target; 1 when value
/// is already <= target or zero. Multiplying by p is exact in floating point.
template <typename Scalar>
Scalar pow2_downscale(Scalar value, Scalar target) {
  using std::ceil;
  using std::log2;
  if (!(value > target) || !(target > Scalar(0))) return Scalar(1);
  const int e = static_cast<int>(ceil(log2(value / target)));
  return std::ldexp(Scalar(1), -e);
}

template <typename Scalar>
Scalar l1_norm(const DynMatrix<Scalar>& m) {
  if (m.size() == 0) return Scalar(0);
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

/// The implementations behind the public templates below, on the Scalar type
/// (discretize/zoh_impl.hpp; the double instantiations are compiled once, in
/// src/discretize/zoh.cpp). Same preconditions and results as the public
/// functions; zoh_cost without N takes N = 0.
template <typename Scalar>
ZohResult<Scalar> zoh(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                      const Eigen::Ref<const DynMatrix<Scalar>>& B, Scalar h);
template <typename Scalar>
ZohResult<Scalar> zoh(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                      const Eigen::Ref<const DynMatrix<Scalar>>& B,
                      const Eigen::Ref<const DynMatrix<Scalar>>& Bz, Scalar h);
template <typename Scalar>
ZohCostResult<Scalar> zoh_cost(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                               const Eigen::Ref<const DynMatrix<Scalar>>& B,
                               const Eigen::Ref<const DynMatrix<Scalar>>& Q,
                               const Eigen::Ref<const DynMatrix<Scalar>>& R,
                               const Eigen::Ref<const DynMatrix<Scalar>>& N, Scalar h);
template <typename Scalar>
ZohCostResult<Scalar> zoh_cost(const Eigen::Ref<const DynMatrix<Scalar>>& A,
                               const Eigen::Ref<const DynMatrix<Scalar>>& B,
                               const Eigen::Ref<const DynMatrix<Scalar>>& Q,
                               const Eigen::Ref<const DynMatrix<Scalar>>& R, Scalar h);

}  // namespace detail

/// Zero-order-hold discretisation, Eq. (3.22): Ad = e^{Ah}, Bd = int_0^h e^{At} dt B,
/// by one block exponential (Van Loan 1978); never through A^-1.
/// @throws DimensionError, InvalidArgument (see the header comment).
template <typename DerivedA, typename DerivedB>
ZohResult<typename DerivedA::Scalar> zoh(const Eigen::MatrixBase<DerivedA>& A,
                                         const Eigen::MatrixBase<DerivedB>& B,
                                         typename DerivedA::Scalar h) {
  using Scalar = typename DerivedA::Scalar;
  static_assert(std::is_same<Scalar, typename DerivedB::Scalar>::value,
                "zoh: A and B must have the same Scalar type");
  return detail::zoh<Scalar>(A, B, h);
}

/// Zero-order-hold discretisation with a disturbance input, Eq. (3.22):
/// also Bzd = int_0^h e^{At} dt Bz. B and Bz are the inputs of the same block
/// exponential. @throws DimensionError, InvalidArgument.
template <typename DerivedA, typename DerivedB, typename DerivedBz>
ZohResult<typename DerivedA::Scalar> zoh(const Eigen::MatrixBase<DerivedA>& A,
                                         const Eigen::MatrixBase<DerivedB>& B,
                                         const Eigen::MatrixBase<DerivedBz>& Bz,
                                         typename DerivedA::Scalar h) {
  using Scalar = typename DerivedA::Scalar;
  static_assert(std::is_same<Scalar, typename DerivedB::Scalar>::value &&
                    std::is_same<Scalar, typename DerivedBz::Scalar>::value,
                "zoh: A, B and Bz must have the same Scalar type");
  return detail::zoh<Scalar>(A, B, Bz, h);
}

/// Exact discretisation of the continuous cost int_0^h (x'Qx + 2x'Nu + u'Ru) dt
/// under zero-order hold (Van Loan 1978, Theorem 1):
/// expm(h [[-F', W], [0, F]]) = [[*, G12], [0, G22]], Wd = G22' G12,
/// F = [[A, B], [0, 0]], W = [[Q, N], [N', R]]; Qd = Wd(0:n, 0:n),
/// Nd = Wd(0:n, n:), Rd = Wd(n:, n:). Also returns Ad, Bd (from G22).
/// @throws DimensionError, InvalidArgument (see the header comment).
template <typename DerivedA, typename DerivedB, typename DerivedQ, typename DerivedR,
          typename DerivedN>
ZohCostResult<typename DerivedA::Scalar> zoh_cost(const Eigen::MatrixBase<DerivedA>& A,
                                                  const Eigen::MatrixBase<DerivedB>& B,
                                                  const Eigen::MatrixBase<DerivedQ>& Q,
                                                  const Eigen::MatrixBase<DerivedR>& R,
                                                  const Eigen::MatrixBase<DerivedN>& N,
                                                  typename DerivedA::Scalar h) {
  using Scalar = typename DerivedA::Scalar;
  static_assert(std::is_same<Scalar, typename DerivedB::Scalar>::value &&
                    std::is_same<Scalar, typename DerivedQ::Scalar>::value &&
                    std::is_same<Scalar, typename DerivedR::Scalar>::value &&
                    std::is_same<Scalar, typename DerivedN::Scalar>::value,
                "zoh_cost: A, B, Q, R and N must have the same Scalar type");
  return detail::zoh_cost<Scalar>(A, B, Q, R, N, h);
}

/// zoh_cost without a cross term (N = 0). @throws DimensionError, InvalidArgument.
template <typename DerivedA, typename DerivedB, typename DerivedQ, typename DerivedR>
ZohCostResult<typename DerivedA::Scalar> zoh_cost(const Eigen::MatrixBase<DerivedA>& A,
                                                  const Eigen::MatrixBase<DerivedB>& B,
                                                  const Eigen::MatrixBase<DerivedQ>& Q,
                                                  const Eigen::MatrixBase<DerivedR>& R,
                                                  typename DerivedA::Scalar h) {
  using Scalar = typename DerivedA::Scalar;
  return detail::zoh_cost<Scalar>(A, B, Q, R, h);
}

}  // namespace discretize
}  // namespace adastab

#include "adastab/discretize/zoh_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace discretize {
namespace detail {
extern template ZohResult<double> zoh<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                              const Eigen::Ref<const Eigen::MatrixXd>&, double);
extern template ZohResult<double> zoh<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                              const Eigen::Ref<const Eigen::MatrixXd>&,
                                              const Eigen::Ref<const Eigen::MatrixXd>&, double);
extern template ZohCostResult<double> zoh_cost<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&, double);
extern template ZohCostResult<double> zoh_cost<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&, double);
}  // namespace detail
}  // namespace discretize
}  // namespace adastab
