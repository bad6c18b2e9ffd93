// An outside program that links only adastab::core: discretise a damped
// oscillator, design its LQR, and run the adaptive AR-LQR (Alg. 3.4) on it
// for a few samples of a harmonic disturbance. Needs Eigen and nothing else.
#include <adastab/control/ar_lqr_infinite.hpp>
#include <adastab/discretize/zoh.hpp>
#include <adastab/linalg/checks.hpp>
#include <adastab/linalg/riccati.hpp>
#include <adastab/version.hpp>

#include <cmath>
#include <cstring>
#include <iostream>

int main() {
  if (std::strcmp(adastab::version_string(), ADASTAB_VERSION_STRING) != 0) return 1;
  Eigen::Matrix2d A;
  A << 0, 1, -4, -0.2;
  Eigen::Matrix<double, 2, 1> B(0, 1);
  const auto d = adastab::discretize::zoh(A, B, 0.01);
  const auto lq = adastab::linalg::solve_dare(d.Ad, d.Bd, Eigen::Matrix2d::Identity().eval(),
                                              Eigen::Matrix<double, 1, 1>::Identity().eval());
  const Eigen::MatrixXd Acl = d.Ad - d.Bd * lq.K;
  if (!(adastab::linalg::spectral_radius(Acl) < 1.0)) return 1;
  try {
    adastab::require_positive_definite("R", Eigen::Matrix2d::Zero().eval());
    return 1;
  } catch (const adastab::InvalidArgument&) {
  }
  // The adaptive controller on the same plant, disturbance entering with B.
  adastab::control::ArLqrInfinite<double> ctl(A, B, B, 0.01, Eigen::Matrix2d::Identity(),
                                              Eigen::Matrix<double, 1, 1>::Identity());
  Eigen::Vector2d x(0.1, 0.0);
  Eigen::Matrix<double, 1, 1> z;
  for (int k = 0; k < 200; ++k) {
    z(0) = std::sin(0.05 * k);
    const Eigen::VectorXd& u = ctl.update({0.01 * k, x, z});
    if (!u.allFinite()) return 1;
    x = d.Ad * x + d.Bd * (u + z);
  }
  if (!x.allFinite()) return 1;
  std::cout << "consumer_core: ok (adastab " << adastab::version_string() << ", K = " << lq.K
            << ", AR order " << ctl.diagnostics().ar_order << ")\n";
  return 0;
}
