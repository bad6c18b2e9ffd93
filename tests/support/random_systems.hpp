// tests/support/random_systems.hpp -- seeded random test systems shared by the
// test suites and benchmarks (namespace adastab::test).
//
//  * random_spd(n, rng): Q diag(d) Q' with Q a random orthogonal matrix (QR of a
//    Gaussian matrix) and d uniform in [0.5, 10]: symmetric positive definite,
//    condition number <= 20.
//  * mechanical_system(dof, inputs, rng): A = [[0, I], [-K, -C]] (2 dof square)
//    with K = random_spd (stiffness, omega^2 in [0.5, 10]) and C = 0.1 random_spd
//    (light damping, asymptotically stable), B = [0; F] with F Gaussian
//    (dof x inputs).
// Everything is deterministic for a given std::mt19937 state.
#pragma once

#include <Eigen/Dense>
#include <random>

namespace adastab {
namespace test {

template <typename Scalar = double>
using TestMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// Gaussian (standard normal) rows x cols matrix.
template <typename Scalar = double>
TestMatrix<Scalar> random_gaussian(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::normal_distribution<double> dist(0.0, 1.0);
  TestMatrix<Scalar> g(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) g(i, j) = static_cast<Scalar>(dist(rng));
  return g;
}

/// Random symmetric positive definite n x n matrix, eigenvalues in [0.5, 10].
template <typename Scalar = double>
TestMatrix<Scalar> random_spd(Eigen::Index n, std::mt19937& rng) {
  const TestMatrix<double> g = random_gaussian<double>(n, n, rng);
  const TestMatrix<double> q = Eigen::HouseholderQR<TestMatrix<double>>(g).householderQ();
  std::uniform_real_distribution<double> eig(0.5, 10.0);
  Eigen::VectorXd d(n);
  for (Eigen::Index i = 0; i < n; ++i) d(i) = eig(rng);
  TestMatrix<double> s = q * d.asDiagonal() * q.transpose();
  s = (s + s.transpose()).eval() / 2.0;  // eval: the right side reads s
  return s.cast<Scalar>();
}

template <typename Scalar = double>
struct MechanicalSystem {
  TestMatrix<Scalar> A;  ///< 2 dof x 2 dof, [[0, I], [-K, -C]]
  TestMatrix<Scalar> B;  ///< 2 dof x inputs, [0; F]
};

/// Random damped mechanical system M = I, K and C random SPD (see above).
template <typename Scalar = double>
MechanicalSystem<Scalar> mechanical_system(Eigen::Index dof, Eigen::Index inputs, std::mt19937& rng) {
  const TestMatrix<double> K = random_spd<double>(dof, rng);
  const TestMatrix<double> C = 0.1 * random_spd<double>(dof, rng);
  const TestMatrix<double> F = random_gaussian<double>(dof, inputs, rng);
  TestMatrix<double> A = TestMatrix<double>::Zero(2 * dof, 2 * dof);
  A.topRightCorner(dof, dof).setIdentity();
  A.bottomLeftCorner(dof, dof) = -K;
  A.bottomRightCorner(dof, dof) = -C;
  TestMatrix<double> B = TestMatrix<double>::Zero(2 * dof, inputs);
  B.bottomRows(dof) = F;
  return {A.cast<Scalar>(), B.cast<Scalar>()};
}

}  // namespace test
}  // namespace adastab
