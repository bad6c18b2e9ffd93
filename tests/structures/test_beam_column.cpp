// Tests of structures/beam_column.hpp (2-D Euler-Bernoulli beam-column element)
// through single elements and small Frame2d models.
// Oracles: closed forms of beam theory -- cantilever tip deflection P L^3/(3EI)
// and rotation P L^2/(2EI) (exact for Hermite elements at any n), axial
// deflection P L/(EA), Timoshenko tip deflection P L^3/(3EI) + P L/(G A_s),
// clamped-clamped beam frequencies (beta_n L = 4.7300, 7.8532, 10.9956),
// rigid-body kinetic energies (total mass, rotary inertia m L^2/3 about an end),
// the three rigid-body null vectors of the stiffness.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <adastab/structures/beam_column.hpp>
#include <adastab/structures/frame2d.hpp>
#include <adastab/structures/modal.hpp>
#include <cmath>
#include <cstdio>
#include <limits>

namespace {

using namespace adastab::structures;
using Frame = Frame2d<double>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
const double kPi = 3.14159265358979323846;

BeamSection<double> steel() {
  BeamSection<double> s;
  s.E = 2.0e11;
  s.A = 4.0e-3;
  s.I = 2.5e-5;
  s.rho = 7850;
  s.name = "test";
  return s;
}

// A straight member of length L at angle phi, clamped at its first node.
struct Cantilever {
  Frame frame;
  Eigen::Index tip;
};
Cantilever cantilever(const BeamSection<double>& s, double L, double phi, int n,
                      MassMatrixKind kind = MassMatrixKind::Consistent) {
  FrameOptions o;
  o.elements_per_member = n;
  o.mass_kind = kind;
  Cantilever c{Frame(o), 0};
  const auto a = c.frame.add_node(0.3, -0.2);
  c.tip = c.frame.add_node(0.3 + L * std::cos(phi), -0.2 + L * std::sin(phi));
  c.frame.add_member(a, c.tip, s);
  c.frame.restrain_all(a);
  c.frame.assemble();
  return c;
}

Eigen::VectorXd static_solve(const Frame& f, const Eigen::VectorXd& load) {
  Eigen::MatrixXd K(f.stiffness());
  return K.ldlt().solve(load);
}

TEST(BeamColumn, CantileverTipDeflectionAndRotationExactForAnyN) {
  const auto s = steel();
  const double L = 3.7, P = 1.0e4;
  for (int n : {1, 3, 8}) {
    for (double phi : {0.0, 0.5, 2.0}) {
      auto c = cantilever(s, L, phi, n);
      // transverse load P at the tip (perpendicular to the axis, +90 deg)
      Eigen::VectorXd f = c.frame.point_load(c.tip, Dof::Ux, -P * std::sin(phi)) +
                          c.frame.point_load(c.tip, Dof::Uy, P * std::cos(phi));
      const Eigen::VectorXd d = static_solve(c.frame, f);
      const double ux = d(c.frame.equation(c.tip, Dof::Ux)), uy = d(c.frame.equation(c.tip, Dof::Uy));
      const double transverse = -ux * std::sin(phi) + uy * std::cos(phi);
      const double axial = ux * std::cos(phi) + uy * std::sin(phi);
      const double v_exact = P * L * L * L / (3 * s.E * s.I);
      const double t_exact = P * L * L / (2 * s.E * s.I);
      EXPECT_NEAR(transverse / v_exact, 1.0, 1e-10) << "n=" << n << " phi=" << phi;
      EXPECT_NEAR(d(c.frame.equation(c.tip, Dof::Rz)) / t_exact, 1.0, 1e-10);
      EXPECT_NEAR(axial / v_exact, 0.0, 1e-10);
    }
  }
}

TEST(BeamColumn, AxialDeflection) {
  const auto s = steel();
  const double L = 5.0, P = 2.0e5;
  for (int n : {1, 4}) {
    const double phi = 1.1;
    auto c = cantilever(s, L, phi, n);
    Eigen::VectorXd f = c.frame.point_load(c.tip, Dof::Ux, P * std::cos(phi)) +
                        c.frame.point_load(c.tip, Dof::Uy, P * std::sin(phi));
    const Eigen::VectorXd d = static_solve(c.frame, f);
    const double axial = d(c.frame.equation(c.tip, Dof::Ux)) * std::cos(phi) +
                         d(c.frame.equation(c.tip, Dof::Uy)) * std::sin(phi);
    EXPECT_NEAR(axial / (P * L / (s.E * s.A)), 1.0, 1e-10);
    EXPECT_NEAR(d(c.frame.equation(c.tip, Dof::Rz)), 0.0, 1e-14);
  }
}

TEST(BeamColumn, TimoshenkoShearTermAddsPLOverGAs) {
  auto s = steel();
  s.G = 8.0e10;
  s.shear_area = 1.5e-3;
  const double L = 1.2, P = 1.0e4;  // stocky: shear deflection matters
  for (int n : {1, 5}) {
    auto c = cantilever(s, L, 0.0, n);
    const Eigen::VectorXd d = static_solve(c.frame, c.frame.point_load(c.tip, Dof::Uy, P));
    const double exact = P * L * L * L / (3 * s.E * s.I) + P * L / (s.G * s.shear_area);
    EXPECT_NEAR(d(c.frame.equation(c.tip, Dof::Uy)) / exact, 1.0, 1e-10) << n;
  }
}

TEST(BeamColumn, StiffnessHasExactlyTheThreeRigidBodyModes) {
  const auto s = steel();
  const double x1 = 0.4, y1 = 1.0, x2 = 2.9, y2 = -0.7;
  const auto K = beam_column_global_stiffness(s, x1, y1, x2, y2);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  Vec6 tx, ty, rot;
  tx << 1, 0, 0, 1, 0, 0;
  ty << 0, 1, 0, 0, 1, 0;
  rot << -y1, x1, 1, -y2, x2, 1;  // small rotation about the origin
  for (const Vec6& r : {tx, ty, rot}) EXPECT_LT((K * r).norm(), 1e-9 * K.norm() * r.norm());
  Eigen::SelfAdjointEigenSolver<Matrix6<double>> es(K);
  int positive = 0;
  for (int i = 0; i < 6; ++i) positive += es.eigenvalues()(i) > 1e-9 * es.eigenvalues()(5);
  EXPECT_EQ(positive, 3);
}

TEST(BeamColumn, MassMatricesCarryTotalMassAndRotaryInertia) {
  const auto s = steel();
  const double x1 = -1.0, y1 = 0.5, x2 = 1.5, y2 = 2.0;
  const double L = std::hypot(x2 - x1, y2 - y1), m = s.rho * s.A * L;
  for (auto kind : {MassMatrixKind::Consistent, MassMatrixKind::Lumped}) {
    const auto M = beam_column_global_mass(s, x1, y1, x2, y2, kind);
    EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm());
    Vec6 tx, ty, diag;
    tx << 1, 0, 0, 1, 0, 0;
    ty << 0, 1, 0, 0, 1, 0;
    diag << 0.6, 0.8, 0, 0.6, 0.8, 0;  // translation along a unit vector
    EXPECT_NEAR(tx.dot(M * tx) / m, 1.0, 1e-13);
    EXPECT_NEAR(ty.dot(M * ty) / m, 1.0, 1e-13);
    EXPECT_NEAR(diag.dot(M * diag) / m, 1.0, 1e-13);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6<double>>(M).eigenvalues().minCoeff(), 0.0);
  }
  // Rigid rotation about node 1: the consistent mass interpolates it exactly,
  // kinetic energy of a slender rod about its end: m L^2 / 3.
  const auto Mc = beam_column_global_mass(s, x1, y1, x2, y2, MassMatrixKind::Consistent);
  Vec6 rot;
  rot << 0, 0, 1, -(y2 - y1), (x2 - x1), 1;
  EXPECT_NEAR(rot.dot(Mc * rot) / (m * L * L / 3), 1.0, 1e-13);
}

// Clamped-clamped beam: omega_n = (beta_n L)^2 sqrt(EI / (rho A L^4)).
struct ClampedBeam {
  ModalResult modal;
  Eigen::VectorXd dense;  // generalized eigenvalues by a dense solver
  double exact_hz[3];
};
ClampedBeam clamped_clamped(MassMatrixKind kind, int n) {
  BeamSection<double> s = steel();
  s.A = 1e-2;
  s.I = 1e-6;  // slender: the lowest modes are bending modes
  const double L = 6.0;
  const double betaL[3] = {4.730040744862704, 7.853204624095838, 10.995607838001671};
  FrameOptions o;
  o.elements_per_member = n;
  o.mass_kind = kind;
  Frame f(o);
  const auto a = f.add_node(0, 0), b = f.add_node(L, 0);
  f.add_member(a, b, s);
  f.restrain_all(a);
  f.restrain_all(b);
  f.assemble();
  ClampedBeam c;
  c.modal = lowest_modes(f.stiffness(), f.mass(), 3);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(Eigen::MatrixXd(f.stiffness()),
                                                                Eigen::MatrixXd(f.mass()));
  c.dense = ges.eigenvalues();
  for (int i = 0; i < 3; ++i)
    c.exact_hz[i] = betaL[i] * betaL[i] * std::sqrt(s.E * s.I / (s.rho * s.A)) / (L * L) / (2 * kPi);
  return c;
}

TEST(BeamColumn, ClampedClampedFrequenciesConvergeToClosedForm) {
  // Consistent mass: Rayleigh-Ritz upper bounds, error O(h^4) (ratio ~16 per halving).
  const ClampedBeam c8 = clamped_clamped(MassMatrixKind::Consistent, 8);
  const ClampedBeam c16 = clamped_clamped(MassMatrixKind::Consistent, 16);
  for (int i = 0; i < 3; ++i) {
    const double e8 = c8.modal.frequencies_hz(i) / c8.exact_hz[i] - 1;
    const double e16 = c16.modal.frequencies_hz(i) / c16.exact_hz[i] - 1;
    std::printf("clamped-clamped mode %d: exact %.6f Hz, consistent n=16 %.6f Hz (rel. err %.2e, n=8 %.2e)\n",
                i + 1, c16.exact_hz[i], c16.modal.frequencies_hz(i), e16, e8);
    EXPECT_GT(e16, -1e-12) << "consistent mass gives an upper bound";
    EXPECT_LT(e16, 2e-4);
    EXPECT_GT(e8 / e16, 12.0) << "fourth-order convergence";
    EXPECT_NEAR(c16.modal.eigenvalues(i) / c16.dense(i), 1.0, 1e-10);
    EXPECT_LT(c16.modal.residuals(i), 1e-12);
  }
  // Lumped mass: O(h^2). The dense solver loses accuracy on the lumped M (tiny
  // rotary inertias), hence the looser agreement with it.
  const ClampedBeam l32 = clamped_clamped(MassMatrixKind::Lumped, 32);
  const ClampedBeam l64 = clamped_clamped(MassMatrixKind::Lumped, 64);
  for (int i = 0; i < 3; ++i) {
    const double e32 = std::abs(l32.modal.frequencies_hz(i) / l32.exact_hz[i] - 1);
    const double e64 = std::abs(l64.modal.frequencies_hz(i) / l64.exact_hz[i] - 1);
    std::printf("clamped-clamped mode %d: lumped n=64 rel. err %.2e (n=32 %.2e)\n", i + 1, e64, e32);
    EXPECT_LT(e64, 2e-3);
    EXPECT_GT(e32 / e64, 3.0) << "second-order convergence";
    EXPECT_NEAR(l64.modal.eigenvalues(i) / l64.dense(i), 1.0, 1e-8);
    EXPECT_LT(l64.modal.residuals(i), 1e-12);
  }
}

TEST(BeamColumn, RejectsBadSectionsAndGeometry) {
  auto s = steel();
  EXPECT_THROW(beam_column_local_stiffness(s, 0.0), adastab::InvalidArgument);
  EXPECT_THROW(beam_column_local_stiffness(s, std::numeric_limits<double>::quiet_NaN()),
               adastab::InvalidArgument);
  EXPECT_THROW(beam_column_rotation(0.0, 0.0, 0.0, 0.0), adastab::InvalidArgument);
  EXPECT_THROW(beam_column_rotation(0.0, 0.0, std::numeric_limits<double>::infinity(), 0.0),
               adastab::InvalidArgument);
  auto bad = s;
  bad.E = 0;
  EXPECT_THROW(beam_column_local_stiffness(bad, 1.0), adastab::InvalidArgument);
  bad = s;
  bad.A = -1;
  EXPECT_THROW(beam_column_local_mass(bad, 1.0), adastab::InvalidArgument);
  bad = s;
  bad.I = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(beam_column_local_stiffness(bad, 1.0), adastab::InvalidArgument);
  bad = s;
  bad.rho = -1;
  EXPECT_THROW(beam_column_local_mass(bad, 1.0), adastab::InvalidArgument);
  bad = s;
  bad.shear_area = 1e-3;  // G missing
  try {
    beam_column_local_stiffness(bad, 1.0);
    FAIL() << "expected InvalidArgument";
  } catch (const adastab::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("G must be"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'test'"), std::string::npos) << e.what();
  }
}

}  // namespace
