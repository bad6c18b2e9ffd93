// lqr_demo: design a discrete LQR for a damped two-storey shear frame and
// compare the free vibration with and without it.
//
// What it shows: zero-order hold of the continuous model (Eq. 3.22), the DARE
// of Eq. (3.34) without a disturbance model, and the alpha-shifted DARE of
// Eq. (3.46), with the residuals the solvers report.
#include <adastab/discretize/zoh.hpp>
#include <adastab/linalg/checks.hpp>
#include <adastab/linalg/riccati.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

int main() {
  using Mat = Eigen::MatrixXd;
  using Vec = Eigen::VectorXd;
  // Two-storey shear frame: m = 1e5 kg per floor, k = 1e8 N/m per storey,
  // 2 % Rayleigh-like damping; an actuator between ground and first floor.
  const double m = 1e5, k = 1e8, c = 2e5, h = 0.01;
  Mat M = Mat::Identity(2, 2) * m;
  Mat K(2, 2), C(2, 2);
  K << 2 * k, -k, -k, k;
  C << 2 * c, -c, -c, c;
  Mat A = Mat::Zero(4, 4), B = Mat::Zero(4, 1);
  A.topRightCorner(2, 2) = Mat::Identity(2, 2);
  A.bottomLeftCorner(2, 2) = -M.inverse() * K;   // M is diagonal: exact inverse
  A.bottomRightCorner(2, 2) = -M.inverse() * C;
  B(2, 0) = 1.0 / m;

  Mat Q = Mat::Zero(4, 4);
  Q.topLeftCorner(2, 2) = K;          // strain energy ...
  Q.bottomRightCorner(2, 2) = M;      // ... plus kinetic energy (times 2)
  Mat R = Mat::Identity(1, 1) * 1e-6;

  const auto d = adastab::discretize::zoh(A, B, h);
  std::printf("plant: 2-storey shear frame, n = 4 states, m = 1 input, h = %.3f s\n", h);
  std::printf("open-loop spectral radius of Ad: %.6f\n", adastab::linalg::spectral_radius(d.Ad));

  const auto lq = adastab::linalg::solve_dare(d.Ad, d.Bd, Q, R);
  std::printf("DARE (3.34): relative residual %.2e after %d iterations + %d Newton steps\n",
              static_cast<double>(lq.relative_residual), lq.iterations, lq.refinement_steps);
  std::cout << "gain K (u = -K x) [N/m, N/m, N s/m, N s/m]:\n" << lq.K << "\n";
  Mat Acl = d.Ad - d.Bd * lq.K;
  std::printf("closed-loop spectral radius: %.6f\n", adastab::linalg::spectral_radius(Acl));

  adastab::linalg::RiccatiOptions<double> shifted;
  shifted.alpha = 0.98;
  const auto lqa = adastab::linalg::solve_dare(d.Ad, d.Bd, Q, R, shifted);
  std::printf("alpha-shifted DARE (3.46), alpha = %.2f: relative residual %.2e\n", shifted.alpha,
              static_cast<double>(lqa.relative_residual));
  std::cout << "gain K_alpha:\n" << lqa.K << "\n";

  // Free vibration from a 1 cm top-floor displacement: x(k+1) = Ad x(k) + Bd u(k).
  Vec x_open = Vec::Zero(4), x_lqr = Vec::Zero(4);
  x_open(1) = x_lqr(1) = 0.01;
  double j_open = 0, j_lqr = 0, u_peak = 0;
  std::printf("\n%8s %14s %14s %14s\n", "t [s]", "x2 open [m]", "x2 LQR [m]", "u LQR [N]");
  for (int i = 0; i <= 300; ++i) {
    const Vec u = -lq.K * x_lqr;
    if (i % 30 == 0) std::printf("%8.2f %14.6e %14.6e %14.6e\n", i * h, x_open(1), x_lqr(1), u(0));
    j_open += x_open.dot(Q * x_open);
    j_lqr += x_lqr.dot(Q * x_lqr) + u.dot(R * u);
    u_peak = std::max(u_peak, std::abs(u(0)));
    x_open = d.Ad * x_open;
    x_lqr = d.Ad * x_lqr + d.Bd * u;
  }
  std::printf("\ncost over 3 s (sum x'Qx + u'Ru): open loop %.4e, LQR %.4e (ratio %.3f); peak force %.3e N\n",
              j_open, j_lqr, j_lqr / j_open, u_peak);
  std::printf("x0' P x0 (infinite-horizon optimum): %.4e\n",
              (Vec::Unit(4, 1) * 0.01).dot(lq.P * (Vec::Unit(4, 1) * 0.01)));
  return 0;
}
