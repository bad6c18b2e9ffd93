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
// the corrections of docs/interpretations.md#moving-load-model. gamma = [p_i, v_i] (position and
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
               Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const;

  /// Allocating convenience form of realise().
  ParametricRealisation<Scalar> realisation(const Eigen::Ref<const Vector>& gamma) const;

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
  MovingLoadModel(Eigen::Index modes, Scalar L, Scalar mu, Scalar P, Output output = Output::full);

  Eigen::Index parameter_count() const override;
  Eigen::Index state_dim() const override;
  Eigen::Index output_dim() const override;
  TimeDomain domain() const override;
  Eigen::Index modes() const { return n_; }

  /// Eq. (5.84): the modal force vector -(P/mu) sin(l pi p / L), zero off the beam.
  Vector modal_force(Scalar p) const;

 protected:
  void do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                  Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const override;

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
  explicit SinusoidModel(Scalar h);

  Eigen::Index parameter_count() const override;
  Eigen::Index state_dim() const override;
  Eigen::Index output_dim() const override;
  TimeDomain domain() const override;

 protected:
  void do_realise(const Eigen::Ref<const Vector>& gamma, Eigen::Ref<Matrix> A_z,
                  Eigen::Ref<Matrix> C_z, Eigen::Ref<Vector> x_z0) const override;

 private:
  TimeDomain domain_ = TimeDomain::continuous;
  Scalar h_ = Scalar(0);
};

}  // namespace identify
}  // namespace adastab

#include "adastab/identify/parametric_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace identify {
extern template class ParametricDisturbanceModel<double>;
extern template class MovingLoadModel<double>;
extern template class SinusoidModel<double>;
}  // namespace identify
}  // namespace adastab
