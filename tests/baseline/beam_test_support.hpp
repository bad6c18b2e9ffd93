// The beam of thesis Sec. 5.3 on semi-active supports, built from its
// physical parameters (Table 5.12, Eqs. 5.59 and 5.72-5.79) for the tests of
// the semi-active baselines: n sine modes, one spring + controllable damper
// per support, the control u_j in [-1, 1] (Eq. 5.59). Independent of the
// library (plain Eigen).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace adastab {
namespace test {

struct SemiActiveBeam {
  int n = 0;                       // modes
  double mu = 1.38e3, EI = 616e6, L = 120, cmin = 8e3, cmax = 8e5, k = 0;
  std::vector<Eigen::VectorXd> g;  // g_j = [sin(a_j l pi / L)]_l
  Eigen::MatrixXd K, C;            // modal stiffness (beam + springs), mid damping (Eq. 5.76)
  Eigen::MatrixXd A, Bz, Q, W;     // W: energy 0.5 x'Wx = 0.5 V'KV + 0.5 mu V_t'V_t (up to 2/L)
  std::vector<Eigen::MatrixXd> B;
  Eigen::VectorXd umin, umax;

  double c_half() const { return (cmax - cmin) / 2; }
  /// u at which c_j(u) = 0 in Eq. (5.59).
  double zero_force_u() const { return -(cmax + cmin) / (cmax - cmin); }
  /// w_t(a_j) = (2/L) [0, g_j'] x and w(a_j) = (2/L) [g_j', 0] x.
  Eigen::RowVectorXd support_velocity_row(int j) const {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(2 * n);
    r.tail(n) = (2 / L) * g[static_cast<std::size_t>(j)].transpose();
    return r;
  }
  Eigen::RowVectorXd support_deflection_row(int j) const {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(2 * n);
    r.head(n) = (2 / L) * g[static_cast<std::size_t>(j)].transpose();
    return r;
  }
  /// b_j = [0; -g_j / mu]: the modal load of a unit support force (Eq. 5.69).
  Eigen::VectorXd force_direction(int j) const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n);
    b.tail(n) = -g[static_cast<std::size_t>(j)] / mu;
    return b;
  }
};

/// positions: a_j / L.
inline SemiActiveBeam semi_active_beam(int n, const std::vector<double>& positions) {
  SemiActiveBeam b;
  b.n = n;
  b.k = 0.05 * 48 * b.EI / (b.L * b.L * b.L);
  const double pi = std::acos(-1.0);
  const int m = static_cast<int>(positions.size());
  Eigen::MatrixXd Gs = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd gj(n);
    for (int l = 1; l <= n; ++l) gj(l - 1) = std::sin(positions[static_cast<std::size_t>(j)] * l * pi);
    b.g.push_back(gj);
    Gs += gj * gj.transpose();
  }
  Eigen::VectorXd h4(n);
  for (int l = 1; l <= n; ++l) h4(l - 1) = std::pow(static_cast<double>(l), 4);
  b.K = b.EI * std::pow(pi / b.L, 4) * Eigen::MatrixXd(h4.asDiagonal()) + (2 * b.k / b.L) * Gs;
  b.C = (b.cmax + b.cmin) / b.L * Gs;
  b.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  b.A.topRightCorner(n, n).setIdentity();
  b.A.bottomLeftCorner(n, n) = -b.K / b.mu;
  b.A.bottomRightCorner(n, n) = -b.C / b.mu;
  for (int j = 0; j < m; ++j) {
    Eigen::MatrixXd Bj = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    Bj.bottomRightCorner(n, n) = -(b.cmax - b.cmin) / b.L * b.g[static_cast<std::size_t>(j)] *
                                 b.g[static_cast<std::size_t>(j)].transpose() / b.mu;
    b.B.push_back(Bj);
  }
  b.Bz = Eigen::MatrixXd::Zero(2 * n, n);
  b.Bz.bottomRows(n).setIdentity();
  b.Q = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  b.Q.topLeftCorner(n, n) = (2 / b.L) * Eigen::MatrixXd::Identity(n, n);
  b.W = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  b.W.topLeftCorner(n, n) = b.K;
  b.W.bottomRightCorner(n, n) = b.mu * Eigen::MatrixXd::Identity(n, n);
  b.umin = Eigen::VectorXd::Constant(m, -1.0);
  b.umax = Eigen::VectorXd::Constant(m, 1.0);
  return b;
}

}  // namespace test
}  // namespace adastab
