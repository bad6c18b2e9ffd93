// An outside project built against the installed adastab package: discretise
// a damped oscillator, design its LQR and check the closed loop.
#include <adastab/discretize/zoh.hpp>
#include <adastab/linalg/checks.hpp>
#include <adastab/linalg/riccati.hpp>

#include <iostream>

int main() {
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
  std::cout << "consumer: ok (K = " << lq.K << ", residual " << lq.relative_residual << ")\n";
  return 0;
}
