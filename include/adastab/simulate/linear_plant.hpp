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
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>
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
  LinearPlant(const Matrix& A, const Matrix& B)
      : LinearPlant(A, B, Matrix::Zero(A.rows(), 0)) {}
  /// x' = A x + B u + Bz z, y = x.
  LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz)
      : LinearPlant(A, B, Bz, Matrix::Identity(A.rows(), A.rows()), Matrix::Zero(A.rows(), B.cols()),
                    Matrix::Zero(A.rows(), Bz.cols())) {}
  /// x' = A x + B u + Bz z, y = C x + D u + Dz z.
  LinearPlant(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C, const Matrix& D,
              const Matrix& Dz)
      : Base(checked_rows(A), B.cols(), Bz.cols(), C.rows()) {
    check_all(A, B, Bz, C, D, Dz);
    A_ = A, B_ = B, Bz_ = Bz, C_ = C, D_ = D, Dz_ = Dz;
    const Eigen::Index p = xi_size();
    xi_ = Vector::Zero(p);
    Wxi_ = Vector::Zero(p);
    x_next_ = Vector::Zero(this->state_size());
    cache_.reserve(kCacheSize);
  }

  const char* name() const noexcept override { return "LinearPlant"; }
  bool is_linear() const noexcept override { return true; }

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
                    const Matrix& D, const Matrix& Dz) {
    check_all(A, B, Bz, C, D, Dz);
    if (A.rows() != this->state_size() || B.cols() != this->input_size() ||
        Bz.cols() != this->disturbance_size() || C.rows() != this->output_size())
      throw DimensionError("A", "set_matrices must keep the plant's dimensions (n, m, n_z, n_y)");
    A_ = A, B_ = B, Bz_ = Bz, C_ = C, D_ = D, Dz_ = Dz;
    cache_.clear();
  }
  /// New A, B, Bz (outputs unchanged). @throws DimensionError, InvalidArgument.
  void set_matrices(const Matrix& A, const Matrix& B, const Matrix& Bz) {
    set_matrices(A, B, Bz, C_, D_, Dz_);
  }
  /// New A (B, Bz and outputs unchanged). @throws DimensionError, InvalidArgument.
  void set_A(const Matrix& A) { set_matrices(A, B_, Bz_, C_, D_, Dz_); }

  /// The exact step map for h (computed on first use, then cached).
  /// @throws InvalidArgument when h is not finite and > 0.
  const Discretization& discretization(Scalar h) {
    require_positive("h", h);
    return lookup(h);
  }
  /// Precomputes the step of length h so that the first advance() with it
  /// does not allocate.
  void prepare(Scalar h) override { (void)discretization(h); }

  void derivative(Scalar, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                  Eigen::Ref<Vector> dx) const override {
    dx.noalias() = A_ * x;
    if (B_.cols() > 0) dx.noalias() += B_ * u;
    if (Bz_.cols() > 0) dx.noalias() += Bz_ * z;
  }

 protected:
  Scalar do_advance(Scalar, Scalar h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override {
    const Discretization& d = lookup(h);
    const Eigen::Index n = this->state_size(), m = this->input_size(), nz = this->disturbance_size();
    xi_.head(n) = x;
    xi_.segment(n, m) = u;
    xi_.segment(n + m, nz) = z0;
    xi_.tail(nz) = (z1 - z0) / h;
    x_next_.noalias() = d.Phi * xi_;
    Scalar cost = Scalar(0);
    if (d.has_cost) {
      Wxi_.noalias() = d.W.template selfadjointView<Eigen::Lower>() * xi_;
      // W is PSD: a negative value is roundoff of a (near) zero integral.
      cost = std::max(Scalar(0), xi_.dot(Wxi_));
    }
    x = x_next_;
    return cost;
  }

  void do_output(Scalar, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                 Eigen::Ref<Vector> y) const override {
    if (y.size() == 0) return;
    y.noalias() = C_ * x;
    if (D_.cols() > 0) y.noalias() += D_ * u;
    if (Dz_.cols() > 0) y.noalias() += Dz_ * z;
  }

  void on_cost_weights_changed() override { cache_.clear(); }

 private:
  static constexpr std::size_t kCacheSize = 8;

  static Eigen::Index checked_rows(const Matrix& A) {
    require_square("A", A);
    return A.rows();
  }

  static void check_all(const Matrix& A, const Matrix& B, const Matrix& Bz, const Matrix& C,
                        const Matrix& D, const Matrix& Dz) {
    require_square("A", A);
    const Eigen::Index n = A.rows(), m = B.cols(), nz = Bz.cols(), ny = C.rows();
    require_size("B", B, n, m);
    require_size("Bz", Bz, n, nz);
    require_size("C", C, ny, n);
    require_size("D", D, ny, m);
    require_size("Dz", Dz, ny, nz);
    require_finite("A", A);
    require_finite("B", B);
    require_finite("Bz", Bz);
    require_finite("C", C);
    require_finite("D", D);
    require_finite("Dz", Dz);
  }

  Eigen::Index xi_size() const {
    return this->state_size() + this->input_size() + 2 * this->disturbance_size();
  }

  static Scalar l1_norm(const Matrix& M) {
    return M.size() == 0 ? Scalar(0) : M.cwiseAbs().colwise().sum().maxCoeff();
  }
  /// Power of two p <= 1 with p * value <= target (exact scaling).
  static Scalar pow2_downscale(Scalar value, Scalar target) {
    if (!(value > target) || !(target > Scalar(0))) return Scalar(1);
    const int e = static_cast<int>(std::ceil(std::log2(static_cast<double>(value / target))));
    return std::ldexp(Scalar(1), -e);
  }

  const Discretization& lookup(Scalar h) {
    for (const Discretization& d : cache_)
      if (d.h == h) return d;
    Discretization d = compute(h);
    if (cache_.size() < kCacheSize) {
      cache_.push_back(std::move(d));
      return cache_.back();
    }
    Discretization& slot = cache_[next_slot_];
    next_slot_ = (next_slot_ + 1) % kCacheSize;
    slot = std::move(d);
    return slot;
  }

  Discretization compute(Scalar h) const {
    const Eigen::Index n = this->state_size(), m = this->input_size(), nz = this->disturbance_size();
    const Eigen::Index p = xi_size();
    const Matrix& Q = this->cost_Q();

    // Balance: xi = Dg xi_s, Dg = diag(I, sb I, sz I, sz I), F_s = Dg^-1 F Dg.
    const Scalar normA = l1_norm(A_);
    const Scalar target = normA > Scalar(0) ? normA : Scalar(1) / h;
    const Scalar sb = pow2_downscale(l1_norm(B_), target);
    const Scalar sz = pow2_downscale(l1_norm(Bz_), target);
    Matrix F = Matrix::Zero(p, p);
    F.topLeftCorner(n, n) = A_;
    F.block(0, n, n, m) = sb * B_;
    F.block(0, n + m, n, nz) = sz * Bz_;
    F.block(n + m, n + m + nz, nz, nz).setIdentity();

    Vector dg(p);
    dg.head(n).setOnes();
    dg.segment(n, m).setConstant(sb);
    dg.tail(2 * nz).setConstant(sz);

    Discretization d;
    d.h = h;
    const Matrix hF = h * F;
    const Matrix E = hF.exp();
    // Phi_x = first block row of Dg E Dg^-1 (the x rows of Dg are 1).
    d.Phi = E.topRows(n) * dg.cwiseInverse().asDiagonal();

    d.has_cost = Q.size() > 0 && Q.cwiseAbs().maxCoeff() > Scalar(0);
    if (d.has_cost) {
      const Scalar normF = l1_norm(F);
      const Scalar sq = pow2_downscale(l1_norm(Q), normF > Scalar(0) ? normF : Scalar(1) / h);
      // tau = h / 2^s with ||F tau||_1 <= 1/2.
      int s = 0;
      while (s < 200 && normF * std::ldexp(h, -s) > Scalar(0.5)) ++s;
      const Scalar tau = std::ldexp(h, -s);
      Matrix M = Matrix::Zero(2 * p, 2 * p);
      M.topLeftCorner(p, p) = -tau * F.transpose();
      M.block(0, p, n, n) = (tau * sq) * Q;
      M.bottomRightCorner(p, p) = tau * F;
      const Matrix G = M.exp();
      Matrix Phi = G.bottomRightCorner(p, p);
      Matrix W = Phi.transpose() * G.topRightCorner(p, p);
      W = ((W + W.transpose()) / Scalar(2)).eval();
      for (int k = 0; k < s; ++k) {
        W += Phi.transpose() * W * Phi;
        W = ((W + W.transpose()) / Scalar(2)).eval();
        Phi = (Phi * Phi).eval();
      }
      // Unscale: W = Dg^-1 W_s Dg^-1 / sq.
      const Vector di = dg.cwiseInverse();
      d.W = di.asDiagonal() * W * di.asDiagonal();
      d.W /= sq;
    } else {
      d.W = Matrix::Zero(p, p);
    }
    return d;
  }

  Matrix A_, B_, Bz_, C_, D_, Dz_;
  std::vector<Discretization> cache_;
  std::size_t next_slot_ = 0;
  Vector xi_, Wxi_, x_next_;
};

}  // namespace simulate
}  // namespace adastab
