// Other scalar types than double: the templates stay templates for users who
// need single precision (embedded targets) or extended precision (reference
// solutions). The library compiles the double instantiations once; float and
// long double instantiate from the *_impl.hpp headers in the user's own
// translation unit, which is what this file does.
//
// Two parts:
//  * the adaptive controllers and the simulation engine instantiated
//    explicitly for float, so that a member that does not compile for another
//    scalar type is caught (an implicit instantiation compiles only the
//    members a test happens to call);
//  * the same adaptive controller run in float, double and long double on one
//    plant: the closed loop it applies is stable in each, and the three agree
//    to the precision of the least precise.
// This translation unit is compiled without optimisation (tests/CMakeLists.txt):
// it checks that code compiles and runs, not how fast, and instantiating the
// whole stack twice more at -O3 is most of the cost of a test build.
#include "adastab/control/ar_lqr_finite.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/simulate/linear_plant.hpp"
#include "adastab/simulate/loop.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

// The adaptive controllers of Chapter 3 and the simulation engine, whole.
// (The comparators are templates too, and their float use instantiates the
// same solvers; instantiating each of them whole again costs minutes of
// compile time per class, so they are not.)
template class adastab::control::ArLqrInfinite<float>;
template class adastab::control::ArLqrFinite<float>;
template class adastab::simulate::LinearPlant<float>;
template class adastab::simulate::SampledDataLoop<float>;

namespace {

// A damped two-storey shear frame (m = 1, k = 100, c = 0.5 per storey) with one
// actuator between the storeys and the ground acceleration as the measured
// disturbance channel.
template <typename S>
struct Frame {
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  M A = M::Zero(4, 4), B = M::Zero(4, 1), Bz = M::Zero(4, 1);
  Frame() {
    const S k = 100, c = S(0.5);
    A.topRightCorner(2, 2).setIdentity();
    A.bottomLeftCorner(2, 2) << -2 * k, k, k, -k;
    A.bottomRightCorner(2, 2) << -2 * c, c, c, -c;
    B(2, 0) = 1;
    B(3, 0) = -1;
    Bz(2, 0) = -1;
    Bz(3, 0) = -1;
  }
};

// Runs ArLqrInfinite<S> on the frame under a growing sinusoidal disturbance and
// returns its plant LQR gain; asserts every control is finite and every
// applied closed loop stable (spectral radius of Ad - Bd K below one, computed
// in double).
template <typename S>
Eigen::MatrixXd run_adaptive() {
  using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const Frame<S> f;
  const S h = S(0.02);
  adastab::control::ArLqrInfinite<S> c(f.A, f.B, f.Bz, h, M::Identity(4, 4), M::Identity(1, 1));
  const Eigen::MatrixXd Ad = c.plant().Ad.template cast<double>();
  const Eigen::MatrixXd Bd = c.plant().Bd.template cast<double>();
  V x = V::Zero(4), z(1);
  for (int k = 0; k < 200; ++k) {
    z(0) = S(std::sin(0.3 * k) * (1.0 + 0.01 * k));
    const V& u = c.update(adastab::ControllerInput<S>(S(k) * h, x, z));
    EXPECT_TRUE(u.allFinite()) << "step " << k;
    const Eigen::MatrixXd K = c.diagnostics().state_gain.template cast<double>();
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(Ad - Bd * K, false).eigenvalues();
    EXPECT_LT(ev.cwiseAbs().maxCoeff(), 1.0) << "step " << k;
    x = c.plant().Ad * x + c.plant().Bd * u + c.plant().Bzd * z;
  }
  EXPECT_GT(c.diagnostics().ar_order, 0) << "the disturbance model was never identified";
  return c.plant_gain().template cast<double>();
}

TEST(ScalarTypes, AdaptiveControllerInFloatDoubleAndLongDoubleAgree) {
  const Eigen::MatrixXd Kd = run_adaptive<double>();
  const Eigen::MatrixXd Kf = run_adaptive<float>();
  const Eigen::MatrixXd Kl = run_adaptive<long double>();
  // The plant LQR gain (a DARE on the ZOH model) in each precision: float
  // agrees to a few hundred float epsilons (the DARE's condition number here is
  // modest), long double to double's.
  EXPECT_LT((Kf - Kd).norm(), 1e-3 * Kd.norm());
  EXPECT_LT((Kl - Kd).norm(), 1e-12 * Kd.norm());
}

TEST(ScalarTypes, LongDoubleDareIsMoreAccurateThanDouble) {
  // The scalar DARE p = a^2 p - a^2 b^2 p^2 / (r + b^2 p) + q has the closed
  // form p = (q - r(1 - a^2) + sqrt((q - r(1 - a^2))^2 + 4 q r)) / 2 for b = 1
  // (positive root of b^2 p^2 - (q b^2 - r(1 - a^2)) p - q r = 0).
  const long double a = 0.9L, q = 1.0L, r = 0.01L;
  const long double s = q - r * (1 - a * a);
  const long double p = (s + std::sqrt(s * s + 4 * q * r)) / 2;
  Eigen::Matrix<long double, 1, 1> A, B, Q, R;
  A << a;
  B << 1;
  Q << q;
  R << r;
  const auto res = adastab::linalg::solve_dare(A, B, Q, R);
  EXPECT_LT(std::abs(res.P(0, 0) - p) / p, 1e-17L);
}

}  // namespace
