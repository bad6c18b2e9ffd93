// Shared generators and reference solvers for the identification tests.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

namespace adastab_test_id {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

/// AR process z_k = sum theta_j z_{k-j} + sigma e_k, e ~ N(0, 1), after burn-in.
inline Vec ar_process(const Vec& theta, Eigen::Index N, unsigned seed, double sigma = 1.0,
                      Eigen::Index burn = 1000) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  const Eigen::Index n = theta.size();
  Vec z = Vec::Zero(N + burn);
  for (Eigen::Index k = 0; k < N + burn; ++k) {
    double s = sigma * nd(rng);
    for (Eigen::Index j = 1; j <= n && k - j >= 0; ++j) s += theta(j - 1) * z(k - j);
    z(k) = s;
  }
  return z.tail(N);
}

inline Vec white_noise(Eigen::Index N, unsigned seed) { return ar_process(Vec::Zero(1), N, seed, 1.0, 0); }

/// AR coefficients from characteristic roots: prod (lambda - r_i) = lambda^n - theta' [lambda^(n-1) .. 1].
inline Vec theta_from_roots(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& r : roots) {
    std::vector<std::complex<double>> d(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      d[i] += c[i];
      d[i + 1] -= r * c[i];
    }
    c = d;
  }
  Vec theta(static_cast<Eigen::Index>(roots.size()));
  for (Eigen::Index j = 0; j < theta.size(); ++j) theta(j) = -c[static_cast<std::size_t>(j + 1)].real();
  return theta;
}

/// Reference LS by SVD on the equations k = first..N-1 with n lags.
inline Vec svd_ls(const Vec& z, Eigen::Index first, Eigen::Index n) {
  const Eigen::Index M = z.size() - first;
  Mat X(M, n);
  for (Eigen::Index r = 0; r < M; ++r)
    for (Eigen::Index j = 0; j < n; ++j) X(r, j) = z(first + r - 1 - j);
  const Vec y = z.tail(M);
  Eigen::JacobiSVD<Mat> svd(X, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return svd.solve(y);
}

/// Reference LS by long double normal equations.
inline Vec normal_ls_ld(const Vec& z, Eigen::Index first, Eigen::Index n) {
  using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using VecL = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  MatL H = MatL::Zero(n, n);
  VecL b = VecL::Zero(n);
  for (Eigen::Index k = first; k < z.size(); ++k) {
    VecL phi(n);
    for (Eigen::Index j = 0; j < n; ++j) phi(j) = z(k - 1 - j);
    H += phi * phi.transpose();
    b += phi * static_cast<long double>(z(k));
  }
  return H.ldlt().solve(b).cast<double>();
}

inline double rel_err(const Vec& a, const Vec& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

}  // namespace adastab_test_id
