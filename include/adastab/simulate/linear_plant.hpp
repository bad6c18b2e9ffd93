// adastab/simulate/linear_plant.hpp -- a linear time-invariant plant advanced
// EXACTLY over each sample by block matrix exponentials (Van Loan 1978).
//
// Model
// -----
//     x' = A x + B u + Bz z(t),        y = C x + D u + Dz z,
// u held over [t, t + h] (zero-order hold, thesis Eq. (3.21)), z first-order
// held: z(t + s) = z0 + s d, d = (z1 - z0) / h (z1 = z0: held disturbance).
//
// Exact one-sample map
// --------------------
// With xi = [x; u; zeta; d] (zeta = z(t + s), zeta' = d, u' = d' = 0) the
// interval is the autonomous linear system xi' = F xi,
//     F = [[A, B, Bz, 0], [0, 0, 0, 0], [0, 0, 0, I], [0, 0, 0, 0]],
// so x(t + h) = Phi_x xi(t), Phi_x the first block row of e^{F h} (for z1 = z0
// this is the ZOH of Eq. (3.22): [Ad, Bd, Bzd, .]), and
//     int_0^h x'Q x ds = xi(t)' W xi(t),   W = int_0^h e^{F's} blkdiag(Q,0,0,0) e^{F s} ds.
// Both are exact for piecewise-linear z with breakpoints at the sampling
// instants (in particular for sampled records linearly interpolated).
//
// Algorithm
// ---------
//  * e^{F h}: Eigen's scaling-and-squaring Pade exponential (Higham 2005),
//    after balancing the input columns by exact powers of two (as
//    discretize/zoh.hpp does: a large ||B|| or ||Bz|| must not force needless
//    squarings).
//  * W: C. F. Van Loan, "Computing integrals involving the matrix
//    exponential", IEEE TAC 23(3), 1978: expm(tau [[-F', W], [0, F]]) =
//    [[*, G12], [0, G22]], W(tau) = G22' G12, evaluated at tau = h / 2^s with
//    ||F tau||_1 <= 1/2, then doubled s times by
//        W(2 tau) = W(tau) + Phi(tau)' W(tau) Phi(tau),  Phi(2 tau) = Phi(tau)^2.
//    Evaluating the Van Loan exponential at the full h would form e^{-F'h},
//    which for a stiff, damped A grows like e^{|Re lambda| h} and destroys W
//    by cancellation; at ||F tau|| <= 1/2 it is harmless and every doubling
//    term is positive semidefinite (no cancellation).
//  * Both are computed once per distinct h and cached (up to 8 step lengths:
//    the sample time and the partial steps around events); a step with a
//    cached h costs two matrix-vector products of sizes n x p and p x p
//    (p = n + m + 2 n_z) and performs no heap allocation.
//
// Preconditions (checked; argument names as in the signatures)
// ------------------------------------------------------------
//  A n x n (n >= 1), B n x m, Bz n x n_z, C n_y x n, D n_y x m, Dz n_y x n_z,
//  all finite. set_matrices() keeps every dimension.
// @throws adastab::DimensionError  non-conforming or changed sizes.
// @throws adastab::InvalidArgument a non-finite entry; h <= 0 (advance()).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/simulate/plant.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
class LinearPlant final : public Plant<Scalar> {
  using Base = Plant<Scalar>;

 public:
  using typename Base::ConstRef;
  using typename Base::Matrix;
  using typename Base::Vector;

  /// The exact map of one step of length h.
  struct Discretization {
    Scalar h = Scalar(0);
    /// n x p: x(t + h) = Phi [x; u; z0; (z1 - z0)/h] = Ad x + Bd u + Bzd z0 + Gd (z1 - z0)/h.
    Matrix Phi;
    /// p x p symmetric PSD: int_t^{t+h} x'Q x ds = xi' W xi (lower triangle used).
    Matrix W;
    bool has_cost = false;  ///< Q != 0
  };

  /// x' = A x + B u, y = x.
  LinearPlant(const Matrix& A, const Matrix& B);
  /// x' = A x + B u + Bz z, y = x.
  LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz);
  /// x' = A x + B u + Bz z, y = C x + D u + Dz z.
  LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C, const Matrix& D,
              const Matrix& Dz);

  const char* name() const noexcept override;
  bool is_linear() const noexcept override;

  const Matrix& A() const noexcept { return A_; }
  const Matrix& B() const noexcept { return B_; }
  const Matrix& Bz() const noexcept { return Bz_; }
  const Matrix& C() const noexcept { return C_; }
  const Matrix& D() const noexcept { return D_; }
  const Matrix& Dz() const noexcept { return Dz_; }

  /// New matrices of the same dimensions (a parameter change event); the
  /// cached exponentials are recomputed on the next step.
  /// @throws DimensionError, InvalidArgument.
  void set_matrices(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                    const Matrix& D, const Matrix& Dz);
  /// New A, B, Bz (outputs unchanged). @throws DimensionError, InvalidArgument.
  void set_matrices(const Matrix& A, const Matrix& B, const Matrix& Bz);
  /// New A (B, Bz and outputs unchanged). @throws DimensionError, InvalidArgument.
  void set_A(const Matrix& A);

  /// The exact step map for h (computed on first use, then cached).
  /// @throws InvalidArgument when h is not finite and > 0.
  const Discretization& discretization(Scalar h);
  /// Precomputes the step of length h so that the first advance() with it
  /// does not allocate.
  void prepare(Scalar h) override;

  void derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                  Eigen::Ref<Vector> dx) const override;

 protected:
  Scalar do_advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override;

  void do_output(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                 Eigen::Ref<Vector> y) const override;

  void on_cost_weights_changed() override;

 private:
  static constexpr std::size_t kCacheSize = 8;

  static Eigen::Index checked_rows(const Matrix& A);
  static void check_all(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                        const Matrix& D, const Matrix& Dz);
  Eigen::Index xi_size() const;
  static Scalar l1_norm(const Matrix& M);
  /// Power of two p <= 1 with p * value <= target (exact scaling).
  static Scalar pow2_downscale(Scalar value, Scalar target);
  const Discretization& lookup(Scalar h);
  Discretization compute(Scalar h) const;

  Matrix A_, B_, Bz_, C_, D_, Dz_;
  std::vector<Discretization> cache_;
  std::size_t next_slot_ = 0;
  Vector xi_, Wxi_, x_next_;
};

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/linear_plant_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
extern template class LinearPlant<double>;
}  // namespace simulate
}  // namespace adastab
