// Shear-building identification (identify/shear_building_fit.hpp, thesis
// Appendix A): the fits recover a known synthetic shear building; the
// frequency response equals the state-space transfer function (A.4); the
// static fit equals an independently solved linear least-squares problem on
// data that is not a shear building; every precondition throws.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>

#include "adastab/identify/shear_building_fit.hpp"

namespace {

using adastab::DimensionError;
using adastab::InvalidArgument;
namespace id = adastab::identify;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

// Table A.1-like values (10 floors, to keep the test fast), deliberately uneven.
id::ShearBuildingParameters<double> synthetic(Eigen::Index n) {
  id::ShearBuildingParameters<double> p;
  p.mass.resize(n), p.stiffness.resize(n), p.damping.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    p.mass(j) = 1e5 * (2.3 + 1.1 * std::abs(std::sin(1.7 * double(j) + 0.3)));
    p.stiffness(j) = 1e7 * (3.4 + 7.0 * std::abs(std::cos(0.9 * double(j) + 0.2)));
    p.damping(j) = 1e6 * (0.5 + 2.0 * std::abs(std::sin(2.3 * double(j) + 1.1)));
  }
  return p;
}

TEST(ShearBuilding, ChainMatrixAndFrfAgainstTheStateSpaceTransferFunction) {
  const auto p = synthetic(6);
  const Matrix K = id::storey_chain_matrix<double>(p.stiffness);
  EXPECT_DOUBLE_EQ(K(0, 0), p.stiffness(0) + p.stiffness(1));
  EXPECT_DOUBLE_EQ(K(0, 1), -p.stiffness(1));
  EXPECT_DOUBLE_EQ(K(5, 5), p.stiffness(5));
  EXPECT_DOUBLE_EQ(K(2, 4), 0.0);
  // A rigid floor pattern 1 is loaded only through storey 1: K 1 = k_1 e_1.
  Vector r = K * Vector::Ones(6);
  EXPECT_NEAR(r(0), p.stiffness(0), 1e-6);
  EXPECT_NEAR(r.tail(5).norm(), 0.0, 1e-6);

  // (A.3)-(A.4): G(s) = [I 0] (sI - A)^-1 B, B = [[0, 0], [M^-1, 1]].
  const Eigen::Index n = 6;
  const Matrix M = p.mass.asDiagonal(), C = id::storey_chain_matrix<double>(p.damping);
  Matrix A = Matrix::Zero(2 * n, 2 * n), B = Matrix::Zero(2 * n, n + 1);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -M.inverse() * K;
  A.bottomRightCorner(n, n) = -M.inverse() * C;
  B.bottomLeftCorner(n, n) = M.inverse();
  B.bottomRightCorner(n, 1).setOnes();
  using CM = Eigen::MatrixXcd;
  for (double w : {0.3, 1.9, 7.0}) {
    const CM T = (std::complex<double>(0, w) * CM::Identity(2 * n, 2 * n) - A.cast<std::complex<double>>())
                     .partialPivLu()
                     .solve(B.cast<std::complex<double>>())
                     .topRows(n);
    const CM G = id::shear_building_frf(p, w);
    EXPECT_LT((G - T).norm(), 1e-10 * T.norm()) << "w = " << w;
  }
}

TEST(ShearBuilding, StaticFitRecoversTheStiffnesses) {
  const auto p = synthetic(10);
  const double f = 1e6;
  const Matrix X = f * id::storey_chain_matrix<double>(p.stiffness).inverse();
  const auto r = id::fit_storey_stiffnesses(X, f);
  EXPECT_TRUE(r.report.converged) << r.report.status_text;
  EXPECT_LT(((r.stiffness - p.stiffness).array() / p.stiffness.array()).abs().maxCoeff(), 1e-9);
  EXPECT_LT(r.relative_residual, 1e-10);
  std::cout << "static fit: " << r.report.iterations << " iterations, status " << r.report.status << " ("
            << r.report.status_text << "), residual " << r.relative_residual << "\n";
}

TEST(ShearBuilding, StaticFitOnNonShearDataIsTheLeastSquaresOptimum) {
  // A flexibility with bending (not a shear building): K_s^-1 plus a smooth
  // rank-one "overturning" term. Oracle: normal equations of the linear
  // problem in the compliances, solved here by LDLT.
  const Eigen::Index n = 8;
  const auto p = synthetic(n);
  Matrix F = id::storey_chain_matrix<double>(p.stiffness).inverse();
  Vector h(n);
  for (Eigen::Index i = 0; i < n; ++i) h(i) = std::pow(double(i + 1) / n, 2);
  F += 0.3 * F(n - 1, n - 1) * h * h.transpose();
  const double f = 2.5e5;
  const Matrix X = f * F;
  Matrix N = Matrix::Zero(n, n);
  Vector g = Vector::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index l = 0; l < n; ++l) {
      Vector row = Vector::Zero(n);
      row.head(std::min(i, l) + 1).setOnes();
      N += row * row.transpose();
      g += row * F(i, l);
    }
  const Vector phi = N.ldlt().solve(g);
  ASSERT_TRUE((phi.array() > 0).all());
  const auto r = id::fit_storey_stiffnesses(X, f);
  EXPECT_TRUE(r.report.converged) << r.report.status_text;
  EXPECT_LT((r.stiffness.cwiseInverse() - phi).norm(), 1e-8 * phi.norm());
  EXPECT_GT(r.relative_residual, 1e-3);  // the model cannot fit bending exactly
}

TEST(ShearBuilding, HarmonicFitRecoversMassesAndDampers) {
  const Eigen::Index n = 10;
  const auto p = synthetic(n);
  // (0, f_max] covering the first three modes of this building.
  const Matrix K = id::storey_chain_matrix<double>(p.stiffness);
  const Vector is = p.mass.cwiseSqrt().cwiseInverse();
  Eigen::SelfAdjointEigenSolver<Matrix> es(is.asDiagonal() * K * is.asDiagonal());
  const double f3 = std::sqrt(es.eigenvalues()(2)) / (2 * M_PI);
  const Vector freqs = id::uniform_frequencies(1.05 * f3, 60);
  const auto data = id::shear_building_amplitudes(p, freqs);
  const auto r = id::fit_masses_and_damping(p.stiffness, data);
  EXPECT_TRUE(r.report.converged) << r.report.status_text;
  const double em = ((r.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff();
  const double ec = ((r.parameters.damping - p.damping).array() / p.damping.array()).abs().maxCoeff();
  std::cout << "harmonic fit: " << r.report.iterations << " iterations, " << r.report.function_evaluations
            << " evaluations, status " << r.report.status << " (" << r.report.status_text << "), cost "
            << r.report.initial_cost << " -> " << r.report.final_cost << "; max rel. error mass " << em
            << ", damping " << ec << "; initial mass error "
            << ((r.initial.mass - p.mass).array() / p.mass.array()).abs().maxCoeff() << "\n";
  EXPECT_LT(em, 1e-6);
  EXPECT_LT(ec, 1e-5);
  EXPECT_LT(r.relative_residual, 1e-8);
  // From a poor, uninformed start: uniform masses and dampers.
  id::HarmonicFitOptions far;
  far.initial_mass = Vector::Constant(n, 3e5);
  far.initial_damping = Vector::Constant(n, 3e6);
  const auto r2 = id::fit_masses_and_damping(p.stiffness, data, far);
  EXPECT_TRUE(r2.report.converged) << r2.report.status_text;
  EXPECT_LT(((r2.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff(), 1e-6);
  EXPECT_LT(((r2.parameters.damping - p.damping).array() / p.damping.array()).abs().maxCoeff(), 1e-5);
  std::cout << "harmonic fit from a uniform start: " << r2.report.iterations << " iterations, status "
            << r2.report.status << "\n";
  // The bounded mass map (truth within a factor 2 of the uniform start) and
  // the quasi-static start also recover the truth; a weak prior stays close.
  id::HarmonicFitOptions bounded;
  bounded.mass_bound_ratio = 2.0;
  const auto rb = id::fit_masses_and_damping(p.stiffness, data, bounded);
  EXPECT_TRUE(rb.report.converged) << rb.report.status_text;
  EXPECT_LT(((rb.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff(), 1e-6);
  id::HarmonicFitOptions qs;
  qs.initial_mass_rule = id::InitialMass::QuasiStatic;
  const auto rq = id::fit_masses_and_damping(p.stiffness, data, qs);
  EXPECT_LT(((rq.initial.mass - p.mass).array() / p.mass.array()).abs().maxCoeff(), 0.05);
  EXPECT_LT(((rq.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff(), 1e-6);
  id::HarmonicFitOptions prior;
  prior.mass_prior_weight = 1e-3;
  const auto rp = id::fit_masses_and_damping(p.stiffness, data, prior);
  EXPECT_TRUE(rp.report.converged) << rp.report.status_text;
  EXPECT_LT(((rp.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff(), 0.05);
  std::cout << "bounded: " << rb.report.iterations << " it.; quasi-static start: " << rq.report.iterations
            << " it.; prior 1e-3: " << rp.report.iterations << " it., max rel. mass error "
            << ((rp.parameters.mass - p.mass).array() / p.mass.array()).abs().maxCoeff() << "\n";
  // Unweighted (A.5) literally: the base source dominates, still exact data.
  id::HarmonicFitOptions o;
  o.weighting = id::HarmonicWeighting::Unweighted;
  o.max_iterations = 3;
  const auto capped = id::fit_masses_and_damping(p.stiffness, data, o);
  EXPECT_LE(capped.report.iterations, 3);
  if (!capped.report.converged) {
    EXPECT_EQ(capped.report.status, -3);  // the cap is reported, not hidden
  }
}

TEST(ShearBuilding, Preconditions) {
  const auto p = synthetic(3);
  const Matrix X = id::storey_chain_matrix<double>(p.stiffness).inverse();
  EXPECT_THROW(id::fit_storey_stiffnesses(Matrix(3, 2), 1.0), DimensionError);
  EXPECT_THROW(id::fit_storey_stiffnesses(X, 0.0), InvalidArgument);
  EXPECT_THROW(id::fit_storey_stiffnesses(Matrix::Zero(3, 3), 1.0), InvalidArgument);
  Matrix Xn = X;
  Xn(1, 1) = NAN;
  EXPECT_THROW(id::fit_storey_stiffnesses(Xn, 1.0), InvalidArgument);
  id::StaticFitOptions so;
  so.max_iterations = 0;
  EXPECT_THROW(id::fit_storey_stiffnesses(X, 1.0, so), InvalidArgument);

  auto data = id::shear_building_amplitudes(p, id::uniform_frequencies(1.0, 4));
  EXPECT_THROW(id::fit_masses_and_damping<double>(Vector(), data), DimensionError);
  EXPECT_THROW(id::fit_masses_and_damping<double>(-p.stiffness, data), InvalidArgument);
  auto bad = data;
  bad.amplitude.pop_back();
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, bad), DimensionError);
  bad = data;
  bad.amplitude[0] = Matrix::Zero(3, 3);
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, bad), DimensionError);
  bad = data;
  bad.amplitude[1](0, 0) = -1.0;
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, bad), InvalidArgument);
  bad = data;
  bad.frequency_hz(0) = 0.0;
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, bad), InvalidArgument);
  bad = data;
  for (auto& A : bad.amplitude) A.col(1).setZero();
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, bad), InvalidArgument);
  id::HarmonicFitOptions ho;
  ho.initial_mass = Vector::Ones(2);
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, data, ho), DimensionError);
  ho.initial_mass = -Vector::Ones(3);
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, data, ho), InvalidArgument);
  id::HarmonicFitOptions hb;
  hb.mass_bound_ratio = 0.5;
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, data, hb), InvalidArgument);
  hb.mass_bound_ratio = 0;
  hb.mass_prior_weight = -1;
  EXPECT_THROW(id::fit_masses_and_damping(p.stiffness, data, hb), InvalidArgument);
  EXPECT_THROW(id::uniform_frequencies(0.0, 3), InvalidArgument);
  EXPECT_THROW(id::uniform_frequencies(1.0, 0), InvalidArgument);
  EXPECT_THROW(id::shear_building_frf(p, -1.0), InvalidArgument);
}

}  // namespace
