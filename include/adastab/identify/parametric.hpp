// adastab/identify/parametric.hpp -- parametric disturbance models (Algorithm 3.2).
//
// Thesis Sec. 3.1 "Parametric identification", Eq. (3.20), Algorithm 3.2: when
// the disturbance's dynamics are known up to measurable parameters gamma_i,
// identification is only the evaluation of A_z(gamma_i), C_z(gamma_i) and
// x_z0(gamma_i) for the linear autonomous model
//     x_z' = A_z x_z  (continuous, as Sec. 3.4 uses)  or  x_z(k+1) = A_z x_z(k),
//     z~ = C_z x_z,   x_z(t_i) = x_z0.
// ParametricDisturbanceModel is that interface; realise() writes into
// caller-owned storage (no allocation), realisation() is the allocating form.
//
// MovingLoadModel: beam under a moving force, Sec. 5.3 Eqs. (5.82)-(5.90) with
// the corrections of thesis-notes item 19. gamma = [p_i, v_i] (position and
// velocity of the load). With s_l(t) = sin(l pi p(t) / L), l = 1..n, and
// p(t) = p_i + v_i (t - t_i) (Eq. (5.83)):
//     x_z  = [s; s'],  x_z0 = [sin(l pi p_i/L); (l pi v_i/L) cos(l pi p_i/L)]
//     A_z  = [[0, I], [-(pi v_i/L)^2 H^2, 0]],  H = diag(1..n)   (Eq. (5.89) corrected)
//     force F^(t) = -(P/mu) s(t)                                 (Eq. (5.84))
// so -P/mu sits in the output map, not in the state (Eq. (5.88) printed it in
// x_z0 and A_z's block in the wrong corner). Output maps:
//     full    (default): C_z = [[0, 0], [-(P/mu) I, 0]] (2n x 2n), C_z x_z is the
//                        forcing vector F(t, v) of Eq. (5.77) added to x' in (5.74)
//                        (Eq. (5.89)'s "C_z in R^{2n x n}" is a misprint);
//     modal:             C_z = [-(P/mu) I, 0] (n x 2n), the non-zero part (5.84).
// Off the beam (p_i >= L, the load has left; or p_i < 0, not yet on it) the
// force is zero (Eq. (5.68)): x_z0 = 0. A load that crosses p = L inside
// [t_i, t_{i+1}) is not representable by a linear autonomous model; it is
// caught at the next sample.
//
// SinusoidModel: z(t_i + tau) = a sin(w tau + phi) with measured gamma =
// [w, a, phi] (frequency in rad/s, amplitude, phase at t_i).
//     continuous: A_z = [[0, 1], [-w^2, 0]], x_z0 = [a sin phi; a w cos phi]
//     discrete (period h): A_z = [[cos wh, sin wh], [-sin wh, cos wh]],
//                          x_z0 = [a sin phi; a cos phi]
//     C_z = [1, 0] in both.
//
// @throws DimensionError if gamma or the outputs have the wrong size;
//   InvalidArgument if gamma is not finite (names "gamma"), or on invalid
//   constructor arguments (names them: "modes", "L", "mu", "P", "h").
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace identify {

enum class TimeDomain { continuous, discrete };

template <typename Scalar>
struct ParametricRealisation {
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> A_z;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> C_z;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x_z0;
  TimeDomain domain = TimeDomain::continuous;
};

template <typename Scalar>
class ParametricDisturbanceModel {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  virtual ~ParametricDisturbanceModel() = default;
  /// Size p of gamma.
  virtual Eigen::Index parameter_count() const = 0;
  /// n_z, size of x_z.
  virtual Eigen::Index state_dim() const = 0;
  /// Rows of C_z.
  virtual Eigen::Index output_dim() const = 0;
  /// Whether A_z is a continuous generator or a discrete transition matrix.
  virtual TimeDomain domain() const = 0;

  /// Algorithm 3.2 step 2 into preallocated storage: A_z (state x state),
  /// C_z (output x state), x_z0 (state).
  void realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
               Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const {
    require_size("gamma", gamma, parameter_count(), 1);
    require_finite("gamma", gamma);
    require_size("A_z", A_z, state_dim(), state_dim());
    require_size("C_z", C_z, output_dim(), state_dim());
    require_size("x_z0", x_z0, state_dim(), 1);
    do_realise(gamma, A_z, C_z, x_z0);
  }

  /// Allocating convenience form of realise().
  ParametricRealisation<Scalar> realisation(const Eigen::Ref<const Vector>& gamma) const {
    ParametricRealisation<Scalar> r;
    r.A_z = Matrix::Zero(state_dim(), state_dim());
    r.C_z = Matrix::Zero(output_dim(), state_dim());
    r.x_z0 = Vector::Zero(state_dim());
    r.domain = domain();
    realise(gamma, r.A_z, r.C_z, r.x_z0);
    return r;
  }

 protected:
  virtual void do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                          Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const = 0;
};

template <typename Scalar>
class MovingLoadModel final : public ParametricDisturbanceModel<Scalar> {
 public:
  using typename ParametricDisturbanceModel<Scalar>::Vector;
  using typename ParametricDisturbanceModel<Scalar>::Matrix;
  enum class Output { full, modal };

  /// n modes (thesis: 5), beam length L > 0, linear density mu > 0, force P (< 0 downwards).
  MovingLoadModel(Eigen::Index modes, Scalar L, Scalar mu, Scalar P, Output output = Output::full)
      : n_(modes), L_(L), mu_(mu), P_(P), output_(output) {
    if (modes < 1) throw InvalidArgument("modes", "must be >= 1");
    require_positive("L", L);
    require_positive("mu", mu);
    if (!std::isfinite(static_cast<double>(P))) throw InvalidArgument("P", "must be finite");
  }

  Eigen::Index parameter_count() const override { return 2; }
  Eigen::Index state_dim() const override { return 2 * n_; }
  Eigen::Index output_dim() const override { return output_ == Output::full ? 2 * n_ : n_; }
  TimeDomain domain() const override { return TimeDomain::continuous; }
  Eigen::Index modes() const { return n_; }

  /// Eq. (5.84): the modal force vector -(P/mu) sin(l pi p / L), zero off the beam.
  Vector modal_force(Scalar p) const {
    Vector f = Vector::Zero(n_);
    if (!(p >= Scalar(0) && p < L_)) return f;
    const Scalar pi = Scalar(EIGEN_PI);
    for (Eigen::Index l = 1; l <= n_; ++l) f(l - 1) = -(P_ / mu_) * std::sin(Scalar(l) * pi * p / L_);
    return f;
  }

 protected:
  void do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                  Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const override {
    const Scalar pi = Scalar(EIGEN_PI);
    const Scalar p = gamma(0), v = gamma(1);
    const Scalar w1 = pi * v / L_;
    A_z.setZero();
    A_z.topRightCorner(n_, n_).setIdentity();
    for (Eigen::Index l = 1; l <= n_; ++l) A_z(n_ + l - 1, l - 1) = -(w1 * w1) * Scalar(l * l);
    C_z.setZero();
    const Eigen::Index row0 = output_ == Output::full ? n_ : 0;
    for (Eigen::Index l = 0; l < n_; ++l) C_z(row0 + l, l) = -P_ / mu_;
    x_z0.setZero();
    if (!(p >= Scalar(0) && p < L_)) return;  // load off the beam: zero force
    for (Eigen::Index l = 1; l <= n_; ++l) {
      const Scalar arg = Scalar(l) * pi * p / L_;
      x_z0(l - 1) = std::sin(arg);
      x_z0(n_ + l - 1) = Scalar(l) * w1 * std::cos(arg);
    }
  }

 private:
  Eigen::Index n_;
  Scalar L_, mu_, P_;
  Output output_;
};

template <typename Scalar>
class SinusoidModel final : public ParametricDisturbanceModel<Scalar> {
 public:
  using typename ParametricDisturbanceModel<Scalar>::Vector;
  using typename ParametricDisturbanceModel<Scalar>::Matrix;

  /// Continuous-time model.
  SinusoidModel() = default;
  /// Discrete model with sampling period h > 0.
  explicit SinusoidModel(Scalar h) : domain_(TimeDomain::discrete), h_(h) { require_positive("h", h); }

  Eigen::Index parameter_count() const override { return 3; }
  Eigen::Index state_dim() const override { return 2; }
  Eigen::Index output_dim() const override { return 1; }
  TimeDomain domain() const override { return domain_; }

 protected:
  void do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                  Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const override {
    const Scalar w = gamma(0), a = gamma(1), phi = gamma(2);
    C_z(0, 0) = Scalar(1);
    C_z(0, 1) = Scalar(0);
    if (domain_ == TimeDomain::continuous) {
      A_z << Scalar(0), Scalar(1), -w * w, Scalar(0);
      x_z0 << a * std::sin(phi), a * w * std::cos(phi);
    } else {
      const Scalar c = std::cos(w * h_), s = std::sin(w * h_);
      A_z << c, s, -s, c;
      x_z0 << a * std::sin(phi), a * std::cos(phi);
    }
  }

 private:
  TimeDomain domain_ = TimeDomain::continuous;
  Scalar h_ = Scalar(0);
};

}  // namespace identify
}  // namespace adastab
