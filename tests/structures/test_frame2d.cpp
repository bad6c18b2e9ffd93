// Tests of structures/frame2d.hpp (sparse assembly, supports, masses, ground
// load, selectors), structures/newmark.hpp (sparse average-acceleration
// stepping) and structures/modal.hpp on small frames.
// Oracles: the slope-deflection closed form of a fixed-base portal frame's
// lateral stiffness; an independent dense assembly; a dense Newmark written in
// the total-displacement form; the exact free response exp(A t) x0 of the
// state-space model (second-order convergence); exact energy conservation of
// the undamped trapezoidal rule; a dense generalized eigensolver.
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <adastab/structures/frame2d.hpp>
#include <adastab/structures/modal.hpp>
#include <adastab/structures/newmark.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace {

using namespace adastab::structures;
using Frame = Frame2d<double>;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
const double kPi = 3.14159265358979323846;

BeamSection<double> section(double A, double I, double rho = 7850) {
  BeamSection<double> s;
  s.E = 2.0e11;
  s.A = A;
  s.I = I;
  s.rho = rho;
  return s;
}

// A frame of `storeys` x `bays` (storey height 3.5 m, bay 6 m), fixed bases,
// a nodal mass on every joint above the base.
struct SmallFrame {
  Frame frame;
  std::vector<std::vector<Eigen::Index>> levels;  // joints per level, [0] = base
};
SmallFrame small_frame(int n_sub, int storeys = 2, int bays = 2,
                       MassMatrixKind kind = MassMatrixKind::Consistent) {
  FrameOptions o;
  o.elements_per_member = n_sub;
  o.mass_kind = kind;
  SmallFrame f{Frame(o), {}};
  for (int l = 0; l <= storeys; ++l) {
    f.levels.emplace_back();
    for (int c = 0; c <= bays; ++c) f.levels.back().push_back(f.frame.add_node(6.0 * c, 3.5 * l));
  }
  const auto col = section(1.2e-2, 2.0e-4), beam = section(8.0e-3, 3.0e-4);
  for (int l = 1; l <= storeys; ++l) {
    for (int c = 0; c <= bays; ++c) f.frame.add_member(f.levels[l - 1][c], f.levels[l][c], col);
    for (int c = 0; c < bays; ++c) f.frame.add_member(f.levels[l][c], f.levels[l][c + 1], beam);
    for (auto nd : f.levels[l]) f.frame.add_nodal_mass(nd, 4.0e3, 4.0e3);
  }
  for (auto nd : f.levels[0]) f.frame.restrain_all(nd);
  f.frame.assemble();
  return f;
}

// ---------------------------------------------------------------------------
// Assembly

TEST(Frame2d, PortalFrameLateralStiffnessMatchesSlopeDeflection) {
  // Fixed-base portal, axially rigid members: k = 24 E Ic / h^3 (1 + 6 rho) / (4 + 6 rho),
  // rho = (Ib / L) / (Ic / h).
  const double h = 4.0, L = 7.0, Ic = 2.0e-4, E = 2.0e11;
  for (double Ib : {1.0e-4, 6.0e-4, 3.0e-3}) {
    for (int n : {1, 4}) {
      FrameOptions o;
      o.elements_per_member = n;
      Frame f(o);
      const auto b1 = f.add_node(0, 0), b2 = f.add_node(L, 0), t1 = f.add_node(0, h), t2 = f.add_node(L, h);
      f.add_member(b1, t1, section(1e3, Ic));  // huge A: axially rigid
      f.add_member(b2, t2, section(1e3, Ic));
      f.add_member(t1, t2, section(1e3, Ib));
      f.restrain_all(b1);
      f.restrain_all(b2);
      f.assemble();
      const Vec d = Mat(f.stiffness()).ldlt().solve(f.point_load(t1, Dof::Ux, 1.0));
      const double k = 1.0 / d(f.equation(t1, Dof::Ux));
      const double rho = (Ib / L) / (Ic / h);
      const double exact = 24 * E * Ic / (h * h * h) * (1 + 6 * rho) / (4 + 6 * rho);
      EXPECT_NEAR(k / exact, 1.0, 1e-6) << "Ib=" << Ib << " n=" << n;
    }
  }
}

// Independent dense assembly over ALL DOFs from the element routines.
struct Dense {
  Mat K, M;
};
Dense dense_full(const Frame& f) {
  const Eigen::Index nd = 3 * f.n_nodes();
  Dense d{Mat::Zero(nd, nd), Mat::Zero(nd, nd)};
  for (Eigen::Index e = 0; e < f.n_elements(); ++e) {
    const auto& el = f.element(e);
    const auto& s = f.member(el.member).section;
    const auto a = f.node(el.node1), b = f.node(el.node2);
    const auto ke = beam_column_global_stiffness(s, a.x, a.y, b.x, b.y);
    const auto me = beam_column_global_mass(s, a.x, a.y, b.x, b.y, f.options().mass_kind);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const Eigen::Index gi = 3 * (i < 3 ? el.node1 : el.node2) + i % 3;
        const Eigen::Index gj = 3 * (j < 3 ? el.node1 : el.node2) + j % 3;
        d.K(gi, gj) += ke(i, j);
        d.M(gi, gj) += me(i, j);
      }
  }
  return d;
}

TEST(Frame2d, SparseAssemblyEqualsDenseAssemblyOnFreeDofs) {
  for (auto kind : {MassMatrixKind::Consistent, MassMatrixKind::Lumped}) {
    SmallFrame sf = small_frame(3, 2, 2, kind);
    const Frame& f = sf.frame;
    Dense d = dense_full(f);
    const Eigen::Index nd = 3 * f.n_nodes();
    // nodal masses: 4000 kg on ux, uy of every joint above the base
    for (std::size_t l = 1; l < sf.levels.size(); ++l)
      for (auto nd_ : sf.levels[l]) {
        d.M(3 * nd_, 3 * nd_) += 4.0e3;
        d.M(3 * nd_ + 1, 3 * nd_ + 1) += 4.0e3;
      }
    std::vector<Eigen::Index> free;
    for (Eigen::Index g = 0; g < nd; ++g)
      if (!f.is_restrained(g / 3, static_cast<Dof>(g % 3))) free.push_back(g);
    ASSERT_EQ(static_cast<Eigen::Index>(free.size()), f.n_dofs());
    Mat Kf(f.n_dofs(), f.n_dofs()), Mf(f.n_dofs(), f.n_dofs());
    for (std::size_t i = 0; i < free.size(); ++i) {
      const Eigen::Index ei = f.equation(free[i] / 3, static_cast<Dof>(free[i] % 3));
      for (std::size_t j = 0; j < free.size(); ++j) {
        const Eigen::Index ej = f.equation(free[j] / 3, static_cast<Dof>(free[j] % 3));
        Kf(ei, ej) = d.K(free[i], free[j]);
        Mf(ei, ej) = d.M(free[i], free[j]);
      }
    }
    EXPECT_LT((Mat(f.stiffness()) - Kf).norm(), 1e-13 * Kf.norm());
    EXPECT_LT((Mat(f.mass()) - Mf).norm(), 1e-13 * Mf.norm());
    // ground load: -(M_full r) on the free DOFs, r = 1 on every ux
    Vec r = Vec::Zero(nd);
    for (Eigen::Index g = 0; g < nd; g += 3) r(g) = 1.0;
    const Vec mr = d.M * r;
    const Vec p = f.ground_acceleration_load(Dof::Ux);
    for (std::size_t i = 0; i < free.size(); ++i)
      EXPECT_NEAR(p(f.equation(free[i] / 3, static_cast<Dof>(free[i] % 3))), -mr(free[i]),
                  1e-12 * mr.norm());
    EXPECT_NEAR(f.rigid_body_mass(Dof::Ux) / (r.dot(mr)), 1.0, 1e-13);
    // total mass = members (rho A L) + nodal masses
    double members = 0;
    for (Eigen::Index m = 0; m < f.n_members(); ++m) {
      const auto& mb = f.member(m);
      const auto a = f.node(mb.node1), b = f.node(mb.node2);
      members += mb.section.rho * mb.section.A * std::hypot(b.x - a.x, b.y - a.y);
    }
    EXPECT_NEAR(f.member_mass() / members, 1.0, 1e-13);
    EXPECT_NEAR(f.rigid_body_mass(Dof::Ux) / (members + 6 * 4.0e3), 1.0, 1e-13);
    EXPECT_NEAR(f.rigid_body_mass(Dof::Uy) / (members + 6 * 4.0e3), 1.0, 1e-13);
  }
}

TEST(Frame2d, LevelSelectorAndStoreyForces) {
  SmallFrame sf = small_frame(2, 3, 2);
  const Frame& f = sf.frame;
  const auto S = f.level_selector({sf.levels[1], sf.levels[2], sf.levels[3]});
  ASSERT_EQ(S.rows(), 3);
  // a uniform unit sway of level 2's joints reads 1 on row 1 only
  Vec d = Vec::Zero(f.n_dofs());
  for (auto nd : sf.levels[2]) d(f.equation(nd, Dof::Ux)) = 1.0;
  const Vec y = S * d;
  EXPECT_NEAR(y(0), 0.0, 1e-15);
  EXPECT_NEAR(y(1), 1.0, 1e-15);
  EXPECT_NEAR(y(2), 0.0, 1e-15);
  // storeys between base (restrained) and level 1, 1-2, 2-3
  const auto B = f.storey_force_matrix(sf.levels);
  ASSERT_EQ(B.cols(), 3);
  const Vec ones = Vec::Ones(f.n_dofs());
  const Vec colsum = Mat(B).transpose() * ones;
  EXPECT_NEAR(colsum(0), 3.0, 1e-15);  // reaction on the restrained base is dropped
  EXPECT_NEAR(colsum(1), 0.0, 1e-15);  // self-equilibrated storey pair
  EXPECT_NEAR(colsum(2), 0.0, 1e-15);
  // the storey actuators do work only on the drifts: d' B u = sum_k 3 u_k (q_k - q_{k-1})
  Vec q(4);
  q << 0.0, 0.1, 0.25, 0.3;
  Vec dd = Vec::Zero(f.n_dofs());
  for (int l = 1; l <= 3; ++l)
    for (auto nd : sf.levels[l]) dd(f.equation(nd, Dof::Ux)) = q(l);
  Vec u(3);
  u << 2.0, -1.0, 0.5;
  const double work = dd.dot(B * u);
  EXPECT_NEAR(work, 3 * (u(0) * q(1) + u(1) * (q(2) - q(1)) + u(2) * (q(3) - q(2))), 1e-14);
}

TEST(Frame2d, RayleighCoefficients) {
  const auto t = RayleighCoefficients<double>::thesis();
  EXPECT_EQ(t.alpha, 0.015277);
  EXPECT_EQ(t.beta, 0.12466);
  // docs/interpretations.md#rayleigh-coefficients: the thesis' values are the Hz-as-rad/s reading
  const auto hz = RayleighCoefficients<double>::from_damping_ratio_hz_as_rad(0.05, 0.205, 0.597);
  EXPECT_NEAR(hz.alpha / t.alpha, 1.0, 2e-3);
  EXPECT_NEAR(hz.beta / t.beta, 1.0, 1e-3);
  const auto rad = RayleighCoefficients<double>::from_damping_ratio(0.05, 0.205, 0.597);
  EXPECT_NEAR(rad.damping_ratio_at(0.205), 0.05, 1e-14);
  EXPECT_NEAR(rad.damping_ratio_at(0.597), 0.05, 1e-14);
  EXPECT_NEAR(rad.alpha / (2 * kPi * hz.alpha), 1.0, 1e-12);
  EXPECT_THROW(RayleighCoefficients<double>::from_damping_ratio(-0.1, 1, 2), adastab::InvalidArgument);
  EXPECT_THROW(RayleighCoefficients<double>::from_damping_ratio(0.05, 0, 2), adastab::InvalidArgument);
}

TEST(Frame2d, RejectsBadInput) {
  Frame f;
  const auto a = f.add_node(0, 0), b = f.add_node(0, 3);
  EXPECT_THROW(f.add_node(std::numeric_limits<double>::quiet_NaN(), 0), adastab::InvalidArgument);
  EXPECT_THROW(f.add_member(a, a, section(1e-2, 1e-4)), adastab::InvalidArgument);
  EXPECT_THROW(f.add_member(a, 7, section(1e-2, 1e-4)), adastab::InvalidArgument);
  EXPECT_THROW(f.add_member(a, b, section(1e-2, 1e-4), 0, ""), adastab::InvalidArgument);
  EXPECT_THROW(f.add_member(a, b, section(0.0, 1e-4)), adastab::InvalidArgument);
  EXPECT_THROW(f.add_nodal_mass(a, -1.0, 0.0), adastab::InvalidArgument);
  EXPECT_THROW(f.stiffness(), adastab::InvalidArgument);  // not assembled
  EXPECT_THROW(Frame(FrameOptions{0, MassMatrixKind::Consistent}), adastab::InvalidArgument);
  f.add_member(a, b, section(1e-2, 1e-4));
  f.restrain_all(a);
  f.assemble();
  EXPECT_THROW(f.point_load(a, Dof::Ux, 1.0), adastab::InvalidArgument);  // restrained DOF
  EXPECT_THROW(f.level_selector({{}}), adastab::InvalidArgument);
  EXPECT_THROW(f.storey_force_matrix({{a}}), adastab::DimensionError);
  EXPECT_THROW(f.rigid_body_mass(Dof::Rz), adastab::InvalidArgument);
  f.add_nodal_mass(b, 1.0, 1.0);  // a change invalidates the assembly
  EXPECT_THROW(f.mass(), adastab::InvalidArgument);
  Frame empty;
  EXPECT_THROW(empty.assemble(), adastab::InvalidArgument);
}

// ---------------------------------------------------------------------------
// Modal analysis

// Dense oracle in inverse form: with K = L L', the eigenvalues of
// L^-1 M L^-T are 1 / lambda, computed with absolute error ~ eps / lambda_1, so
// the lowest lambda are relatively accurate (the direct dense generalized
// solver has absolute error ~ eps lambda_max, too coarse for a frame whose
// axial modes are 1e6 times stiffer than its sway modes).
TEST(Modal, LowestModesOfAFrameMatchDenseSolver) {
  SmallFrame sf = small_frame(4, 3, 2);
  const Frame& f = sf.frame;
  const ModalResult r = lowest_modes(f.stiffness(), f.mass(), 6);
  const Eigen::LLT<Mat> llt(Mat(f.stiffness()));
  const Mat Linv = llt.matrixL().solve(Mat::Identity(f.n_dofs(), f.n_dofs()));
  const Mat B = Linv * Mat(f.mass()) * Linv.transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es((B + B.transpose()) / 2, Eigen::EigenvaluesOnly);
  const Vec theta = es.eigenvalues().reverse();  // descending: 1 / lambda ascending
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.eigenvalues(i) * theta(i), 1.0, 1e-11) << i;
    EXPECT_LT(r.residuals(i), 1e-12);
  }
  const Mat G = r.modes.transpose() * (f.mass() * r.modes);
  EXPECT_LT((G - Mat::Identity(6, 6)).norm(), 1e-10);
  // shifted: same spectrum
  ModalOptions o;
  o.shift = -0.5 * r.eigenvalues(0);
  const ModalResult rs = lowest_modes(f.stiffness(), f.mass(), 6, o);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rs.eigenvalues(i) / r.eigenvalues(i), 1.0, 1e-11);
}

TEST(Modal, RejectsBadInputAndReportsFailures) {
  SmallFrame sf = small_frame(1, 1, 1);
  const auto& K = sf.frame.stiffness();
  const auto& M = sf.frame.mass();
  EXPECT_THROW(lowest_modes(K, M, 0), adastab::InvalidArgument);
  EXPECT_THROW(lowest_modes(K, M, static_cast<int>(K.rows()) + 1), adastab::InvalidArgument);
  ModalOptions o;
  o.subspace_size = 1;
  EXPECT_THROW(lowest_modes(K, M, 2, o), adastab::InvalidArgument);
  Eigen::SparseMatrix<double> Kn = K;
  Kn.coeffRef(0, 1) += 1.0e3;  // not symmetric
  EXPECT_THROW(lowest_modes(Kn, M, 2), adastab::InvalidArgument);
  Eigen::SparseMatrix<double> Ms = M.topLeftCorner(3, 3);
  EXPECT_THROW(lowest_modes(K, Ms, 2), adastab::DimensionError);
  // unrestrained frame: K singular -> the factorisation reports it
  Frame free;
  const auto a = free.add_node(0, 0), b = free.add_node(4, 0);
  free.add_member(a, b, section(1e-2, 1e-4));
  free.assemble();
  try {
    lowest_modes(free.stiffness(), free.mass(), 2);
    FAIL() << "expected NumericalError";
  } catch (const adastab::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  // a shift above the lowest eigenvalue makes K - shift M indefinite
  const ModalResult r = lowest_modes(K, M, 2);
  o = ModalOptions{};
  o.shift = 1.5 * r.eigenvalues(0);
  EXPECT_THROW(lowest_modes(K, M, 2, o), adastab::NumericalError);
  // iteration cap
  o = ModalOptions{};
  o.max_iterations = 1;
  EXPECT_THROW(lowest_modes(K, M, 2, o), adastab::NumericalError);
}

// ---------------------------------------------------------------------------
// Newmark average acceleration

// Dense Newmark in the total-displacement form (algebraically different from
// the increment form of the sparse class).
struct DenseNewmark {
  Mat M, C, K;
  Eigen::LDLT<Mat> keff;
  double h;
  Vec d, v, a;
  DenseNewmark(const Mat& M_, const Mat& C_, const Mat& K_, double h_)
      : M(M_), C(C_), K(K_), keff(K_ + (2 / h_) * C_ + (4 / (h_ * h_)) * M_), h(h_),
        d(Vec::Zero(K_.rows())), v(Vec::Zero(K_.rows())), a(Vec::Zero(K_.rows())) {}
  void step(const Vec& f) {
    const Vec dn = keff.solve(f + M * ((4 / (h * h)) * d + (4 / h) * v + a) + C * ((2 / h) * d + v));
    const Vec an = (4 / (h * h)) * (dn - d) - (4 / h) * v - a;
    v = v + 0.5 * h * (a + an);
    a = an;
    d = dn;
  }
};

TEST(Newmark, SparseMatchesDenseOnSmallFrame) {
  SmallFrame sf = small_frame(3, 2, 2);
  const Frame& f = sf.frame;
  const auto C = f.rayleigh_damping(RayleighCoefficients<double>::thesis());
  const double h = 0.01;
  NewmarkAverageAcceleration nm(f.mass(), C, f.stiffness(), h);
  const auto S = f.level_selector({sf.levels[1], sf.levels[2]});
  nm.set_output_selector(S);
  DenseNewmark dn(Mat(f.mass()), Mat(C), Mat(f.stiffness()), h);
  const Vec pg = f.ground_acceleration_load();
  const auto B = f.storey_force_matrix(sf.levels);
  Vec u(2);
  double worst = 0;
  for (int k = 1; k <= 400; ++k) {
    const double t = k * h;
    u << 1e4 * std::sin(3 * t), -5e3 * std::cos(7 * t);
    const Vec fk = pg * (2.0 * std::sin(2 * kPi * 1.3 * t)) + B * u;
    nm.step(fk);
    dn.step(fk);
    worst = std::max(worst, (nm.displacement() - dn.d).norm() / dn.d.norm());
    worst = std::max(worst, (nm.velocity() - dn.v).norm() / dn.v.norm());
    worst = std::max(worst, (nm.acceleration() - dn.a).norm() / dn.a.norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(nm.time(), 4.0, 1e-12);
  EXPECT_EQ(nm.steps(), 400);
  EXPECT_LT((nm.output_displacement() - S * dn.d).norm(), 1e-9 * (S * dn.d).norm());
  EXPECT_LT((nm.output_acceleration() - S * dn.a).norm(), 1e-9 * (S * dn.a).norm());
  // a change of h refactorises once and still agrees with the dense scheme
  DenseNewmark dn2(Mat(f.mass()), Mat(C), Mat(f.stiffness()), 0.005);
  dn2.d = dn.d;
  dn2.v = dn.v;
  dn2.a = dn.a;
  for (int k = 0; k < 50; ++k) {
    const Vec fk = pg * std::cos(0.3 * k);
    nm.step(0.005, fk);
    dn2.step(fk);
  }
  EXPECT_EQ(nm.factorisations(), 2);
  EXPECT_LT((nm.displacement() - dn2.d).norm(), 1e-9 * dn2.d.norm());
}

// Free damped vibration from the static deflection under a lateral load,
// against the exact exp(A t) x0 of x' = A x, A = [[0, I], [-M^-1 K, -M^-1 C]].
TEST(Newmark, SecondOrderConvergenceToExactFreeResponse) {
  SmallFrame sf = small_frame(2, 2, 1);
  const Frame& f = sf.frame;
  const auto C = f.rayleigh_damping(RayleighCoefficients<double>::from_damping_ratio(0.03, 1.0, 5.0));
  const Mat Md(f.mass()), Kd(f.stiffness()), Cd(C);
  const Eigen::Index n = Kd.rows();
  const Vec d0 = Kd.ldlt().solve(f.point_load(sf.levels[2][0], Dof::Ux, 1e5));
  Mat A = Mat::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  const Eigen::LDLT<Mat> Ml(Md);
  A.bottomLeftCorner(n, n) = -Ml.solve(Kd);
  A.bottomRightCorner(n, n) = -Ml.solve(Cd);
  const double T = 1.0;
  Vec x0(2 * n);
  x0 << d0, Vec::Zero(n);
  const Vec xe = (A * T).exp() * x0;
  const ModalResult r = lowest_modes(f.stiffness(), f.mass(), 1);
  const double T1 = 1.0 / r.frequencies_hz(0);
  double err[3];
  int i = 0;
  for (int steps : {200, 400, 800}) {
    NewmarkAverageAcceleration nm(f.mass(), C, f.stiffness(), T / steps);
    nm.set_state_from_load(d0, Vec::Zero(n), Vec::Zero(n));  // a0 = -M^-1 K d0
    for (int k = 0; k < steps; ++k) nm.step(Vec::Zero(n));
    err[i++] = (nm.displacement() - xe.head(n)).norm() / xe.head(n).norm();
  }
  std::printf("free response, T1 = %.4f s: rel. error h=T/200 %.3e, T/400 %.3e, T/800 %.3e\n", T1, err[0],
              err[1], err[2]);
  EXPECT_LT(err[2], 5e-4);
  EXPECT_NEAR(err[0] / err[1], 4.0, 0.4);  // second order
  EXPECT_NEAR(err[1] / err[2], 4.0, 0.4);
}

TEST(Newmark, UndampedFreeVibrationConservesEnergy) {
  SmallFrame sf = small_frame(4, 3, 2);
  const Frame& f = sf.frame;
  const Eigen::SparseMatrix<double> C0(f.n_dofs(), f.n_dofs());
  const Vec d0 = Mat(f.stiffness()).ldlt().solve(f.point_load(sf.levels[3][1], Dof::Ux, 1e5) +
                                                 f.point_load(sf.levels[2][0], Dof::Uy, -3e5));
  const ModalResult r = lowest_modes(f.stiffness(), f.mass(), 1);
  const double T1 = 1.0 / r.frequencies_hz(0);
  for (double h : {T1 / 20, 3 * T1}) {  // also far beyond any explicit stability limit
    NewmarkAverageAcceleration nm(f.mass(), C0, f.stiffness(), h);
    nm.set_state_from_load(d0, Vec::Zero(f.n_dofs()), Vec::Zero(f.n_dofs()));
    const double e0 = nm.energy();
    double drift = 0;
    for (int k = 0; k < 2000; ++k) {
      nm.step(Vec::Zero(f.n_dofs()));
      drift = std::max(drift, std::abs(nm.energy() - e0) / e0);
    }
    // exact conservation up to the roundoff accumulated over 2000 steps
    EXPECT_LT(drift, 1e-9) << "h = " << h;
  }
}

TEST(Newmark, StepDoesNotAllocate) {
  SmallFrame sf = small_frame(4, 3, 2);
  const Frame& f = sf.frame;
  const auto C = f.rayleigh_damping(RayleighCoefficients<double>::thesis());
  NewmarkAverageAcceleration nm(f.mass(), C, f.stiffness(), 0.01);
  nm.set_output_selector(f.level_selector({sf.levels[1], sf.levels[2], sf.levels[3]}));
  const Vec pg = f.ground_acceleration_load();
  Vec load(f.n_dofs());
  nm.step(pg);  // first step outside the scope (nothing should be lazily allocated anyway)
  const long long cholmod_before = nm.cholmod_malloc_count();
  {
    adastab::test::AllocationScope scope;
    for (int k = 0; k < 200; ++k) {
      load = pg * std::sin(0.05 * k);
      nm.step(load);
      nm.step(0.01, load);
    }
    EXPECT_EQ(scope.allocations(), 0);
  }
  EXPECT_EQ(nm.cholmod_malloc_count(), cholmod_before);
  EXPECT_TRUE(nm.displacement().allFinite());
}

TEST(Newmark, RejectsBadInputAndFailedFactorisation) {
  SmallFrame sf = small_frame(1, 1, 1);
  const auto& K = sf.frame.stiffness();
  const auto& M = sf.frame.mass();
  const Eigen::SparseMatrix<double> C(K.rows(), K.cols());
  EXPECT_THROW(NewmarkAverageAcceleration(M, C, K, 0.0), adastab::InvalidArgument);
  EXPECT_THROW(NewmarkAverageAcceleration(M, C, K, std::numeric_limits<double>::infinity()),
               adastab::InvalidArgument);
  const Eigen::SparseMatrix<double> Ms = M.topLeftCorner(3, 3);
  EXPECT_THROW(NewmarkAverageAcceleration(Ms, C, K, 0.01), adastab::DimensionError);
  Eigen::SparseMatrix<double> Kn = K;
  Kn.coeffRef(0, 1) += 1.0e6;
  EXPECT_THROW(NewmarkAverageAcceleration(M, C, Kn, 0.01), adastab::InvalidArgument);
  NewmarkAverageAcceleration nm(M, C, K, 0.01);
  EXPECT_THROW(nm.step(Vec::Zero(K.rows() + 1)), adastab::DimensionError);
  Vec bad = Vec::Zero(K.rows());
  bad(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(nm.step(bad), adastab::InvalidArgument);
  EXPECT_THROW(nm.step(-0.01, Vec::Zero(K.rows())), adastab::InvalidArgument);
  EXPECT_THROW(nm.set_state(Vec::Zero(2), Vec::Zero(2), Vec::Zero(2)), adastab::DimensionError);
  EXPECT_THROW(nm.set_output_selector(Eigen::SparseMatrix<double>(2, 3)), adastab::DimensionError);
  // K_eff not positive definite: a negative-definite "stiffness" with no mass
  const Eigen::SparseMatrix<double> Z(K.rows(), K.cols());
  const Eigen::SparseMatrix<double> negK = -K;
  try {
    NewmarkAverageAcceleration fail(Z, Z, negK, 0.01);
    FAIL() << "expected NumericalError";
  } catch (const adastab::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("effective stiffness"), std::string::npos) << e.what();
  }
  // unrestrained, massless, undamped: K_eff = K singular
  Frame fr;
  const auto a = fr.add_node(0, 0), b = fr.add_node(4, 0);
  fr.add_member(a, b, section(1e-2, 1e-4, 0.0));
  fr.assemble();
  const Eigen::Index nf = fr.n_dofs();
  const Eigen::SparseMatrix<double> Zf(nf, nf);
  EXPECT_THROW(NewmarkAverageAcceleration(Zf, Zf, fr.stiffness(), 0.01), adastab::NumericalError);
  // initial acceleration needs M positive definite when the load is not in equilibrium
  const Eigen::SparseMatrix<double> Kreg = fr.stiffness() + Eigen::SparseMatrix<double>(Mat::Identity(nf, nf).sparseView());
  NewmarkAverageAcceleration nm0(Zf, Zf, Kreg, 0.01);
  EXPECT_THROW(nm0.set_state_from_load(Vec::Zero(nf), Vec::Zero(nf), Vec::Ones(nf)), adastab::NumericalError);
}

}  // namespace
