// An outside program that links only adastab::hinf: the H-infinity norm of a
// damped oscillator (closed form) and an H-infinity design for it. Needs
// Eigen and nothing else.
#include <adastab/baseline/hinf.hpp>
#include <adastab/linalg/hinf_norm.hpp>

#include <cmath>
#include <iostream>

int main() {
  // G(s) = 1 / (s^2 + 2 zeta w s + w^2): ||G||_inf = 1 / (2 zeta sqrt(1 - zeta^2) w^2) for zeta < 1/sqrt(2).
  const double w = 2.0, zeta = 0.05;
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0, 1, -w * w, -2 * zeta * w;
  B << 0, 1;
  C << 1, 0;
  const auto r = adastab::linalg::hinf_norm(A, B, C, D);
  const double exact = 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta) * w * w);
  if (!r.converged || std::abs(r.norm - exact) > 1e-6 * exact) return 1;
  // The measured-disturbance H-infinity design of the same oscillator stabilises it.
  const auto g = adastab::baseline::measured_disturbance_plant<double>(A, B, B, C, Eigen::MatrixXd::Identity(2, 2),
                                                                       Eigen::MatrixXd::Identity(1, 1));
  const auto design = adastab::baseline::hinf_synthesis(g);
  if (!(design.closed_loop_abscissa < 0)) return 1;
  std::cout << "consumer_hinf: ok (||G||_inf = " << r.norm << ", gamma = " << design.gamma << ")\n";
  return 0;
}
