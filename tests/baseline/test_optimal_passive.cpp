// Optimal passive control (thesis Eqs. (3.86)-(3.98)): the Lyapunov cost
// against a brute-force simulated integral, dense Bartels-Stewart vs the
// sparse Kronecker solve (UMFPACK), closed-form optimal damping of a single
// oscillator for both criteria, NLopt and the random search against a fine
// grid on a 2-parameter plant, the infeasibility penalty, status reporting,
// Passive from the result, and every precondition's error.
#include "adastab/baseline/optimal_passive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "support/random_systems.hpp"
#include "support/linalg_scalars.hpp"  // long double / float solvers compiled once

namespace {
using namespace adastab::baseline;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Opts = OptimalPassiveOptions<double>;

// Single damped oscillator x'' + (c0 + u) x' + k x = 0, u in [-h, h].
struct Oscillator {
  double k = 4.0, c0 = 1.5, h = 1.5;
  Mat A() const { return (Mat(2, 2) << 0, 1, -k, -c0).finished(); }
  std::vector<Mat> B() const { return {(Mat(2, 2) << 0, 0, 0, -1).finished()}; }
  Mat Bz() const { return Mat::Zero(2, 1); }
  Vec umin() const { return Vec::Constant(1, -h); }
  Vec umax() const { return Vec::Constant(1, h); }
};

// 2-DOF chain (unit masses), spring matrix K, damper 1 to the ground at mass
// 1, damper 2 between the masses; c_j = c0_j + u_j, u in [-1, 1]^2.
struct Chain {
  Mat A, Bz;
  std::vector<Mat> B;
  Vec umin = Vec::Constant(2, -1.0), umax = Vec::Constant(2, 1.0);
  Chain() {
    const Mat K = (Mat(2, 2) << 3, -1, -1, 1).finished();
    const Mat D1 = (Mat(2, 2) << 1, 0, 0, 0).finished();
    const Mat D2 = (Mat(2, 2) << 1, -1, -1, 1).finished();
    A = Mat::Zero(4, 4);
    A.topRightCorner(2, 2).setIdentity();
    A.bottomLeftCorner(2, 2) = -K;
    A.bottomRightCorner(2, 2) = -(1.2 * D1 + 1.1 * D2);
    Mat B1 = Mat::Zero(4, 4), B2 = Mat::Zero(4, 4);
    B1.bottomRightCorner(2, 2) = -D1;
    B2.bottomRightCorner(2, 2) = -D2;
    B = {B1, B2};
    Bz = (Mat(4, 1) << 0, 0, 1, 0).finished();
  }
};

// Brute-force integral of y'Qy along y' = M y, y(0) = y0: exact steps
// y_{k+1} = expm(M h) y_k and composite Simpson, until ||y|| < 1e-13 ||y0||.
double simulated_cost(const Mat& M, const Mat& Q, const Vec& y0, double h) {
  const Mat Phi = (M * h).exp();
  Vec y = y0;
  double sum = y.dot(Q * y);  // Simpson weights 1, 4, 2, 4, ..., 4, 1 (even number of intervals)
  long k = 0;
  while (true) {
    Vec y1 = Phi * y;
    Vec y2 = Phi * y1;
    const double f1 = y1.dot(Q * y1), f2 = y2.dot(Q * y2);
    sum += 4 * f1 + 2 * f2;
    y = y2;
    k += 2;
    if (y.norm() < 1e-13 * y0.norm() || k > 20000000) {
      sum -= f2;  // the last point has weight 1
      break;
    }
  }
  return sum * h / 3.0;
}

TEST(OptimalPassiveCost, MatchesSimulatedIntegralWithDisturbanceModelAndAlpha) {
  std::mt19937 rng(11);
  const auto ms = adastab::test::mechanical_system<double>(2, 2, rng);
  Mat A = ms.A;
  std::vector<Mat> B(2, Mat::Zero(4, 4));
  B[0].bottomRightCorner(2, 2) = -0.3 * Mat::Identity(2, 2);
  B[1](3, 3) = -0.2;
  const Mat Bz = ms.B.col(0);
  Opts o;
  o.F = (Mat(2, 2) << 0, 1, -2.0, -0.1).finished();  // lightly damped disturbance oscillator
  o.C_z = (Mat(1, 2) << 1, 0).finished();
  o.alpha = -0.05;
  o.criterion = PassiveCriterion::InitialState;
  o.x0 = (Vec(6) << 0.3, -0.2, 0.5, 0.1, 1.0, -0.4).finished();
  const Mat Q = adastab::test::random_spd<double>(4, rng);
  const PassiveCost<double> cost(A, B, Bz, Vec::Constant(2, -1), Vec::Constant(2, 1), Q, o);
  const Vec u = (Vec(2) << 0.4, -0.7).finished();
  const Mat At = cost.augmented_matrix(u);
  const double J = cost(u);
  const double Jsim = simulated_cost(At, cost.augmented_weight(), o.x0, 0.005);
  std::printf("F1 Lyapunov %.12g simulated %.12g rel %.2e\n", J, Jsim, std::abs(J - Jsim) / Jsim);
  EXPECT_NEAR(J, Jsim, 1e-7 * Jsim);
  // F2 = tr(P)/N = mean of the simulated costs from the unit vectors.
  Opts o2 = o;
  o2.criterion = PassiveCriterion::UnitSphereMean;
  const PassiveCost<double> cost2(A, B, Bz, Vec::Constant(2, -1), Vec::Constant(2, 1), Q, o2);
  double mean = 0;
  for (int i = 0; i < 6; ++i) mean += simulated_cost(At, cost.augmented_weight(), Vec::Unit(6, i), 0.005) / 6.0;
  const double J2 = cost2(u);
  std::printf("F2 Lyapunov %.12g simulated %.12g rel %.2e\n", J2, mean, std::abs(J2 - mean) / mean);
  EXPECT_NEAR(J2, mean, 1e-7 * mean);
}

TEST(OptimalPassiveCost, DenseAndSparseKroneckerAgree) {
  std::mt19937 rng(3);
  for (int dof : {3, 6, 10}) {
    const auto ms = adastab::test::mechanical_system<double>(dof, 1, rng);
    const Mat Q = adastab::test::random_spd<double>(2 * dof, rng);
    const Mat Pd = adastab::linalg::solve_lyapunov(ms.A, Q);
    const Mat Ps = solve_lyapunov_kronecker<double>(ms.A, Q);
    const double rel = (Pd - Ps).norm() / Pd.norm();
    std::printf("N = %d: ||P_dense - P_sparse|| / ||P|| = %.2e\n", 2 * dof, rel);
    EXPECT_LT(rel, 1e-10);
    // The Kronecker solution is a true Lyapunov solution (not of A P + P A', the thesis' typo).
    EXPECT_LT((ms.A.transpose() * Ps + Ps * ms.A + Q).norm() / Q.norm(), 1e-10);
  }
  // Through PassiveCost, with a disturbance block (N = 8 + 2).
  const auto ms = adastab::test::mechanical_system<double>(4, 1, rng);
  std::vector<Mat> B(1, Mat::Zero(8, 8));
  B[0].bottomRightCorner(4, 4) = -0.2 * Mat::Identity(4, 4);
  Opts o;
  o.F = (Mat(2, 2) << 0, 1, -1, 0).finished();
  o.C_z = (Mat(1, 2) << 1, 0).finished();
  o.alpha = -0.1;
  o.solver = KroneckerSolver::Dense;
  const Mat Q = adastab::test::random_spd<double>(8, rng);
  const PassiveCost<double> dense(ms.A, B, ms.B, Vec::Constant(1, -1), Vec::Constant(1, 1), Q, o);
  o.solver = KroneckerSolver::Sparse;
  const PassiveCost<double> sparse(ms.A, B, ms.B, Vec::Constant(1, -1), Vec::Constant(1, 1), Q, o);
  EXPECT_FALSE(dense.uses_sparse());
  EXPECT_TRUE(sparse.uses_sparse());
  const Vec u = Vec::Constant(1, 0.3);
  const Mat Pd = dense.lyapunov_solution(u), Ps = sparse.lyapunov_solution(u);
  EXPECT_LT((Pd - Ps).norm() / Pd.norm(), 1e-10);
  EXPECT_NEAR(dense(u), sparse(u), 1e-10 * dense(u));
  // Auto switches at the threshold.
  o.solver = KroneckerSolver::Auto;
  o.sparse_threshold = 100;
  EXPECT_TRUE(PassiveCost<double>(ms.A, B, ms.B, Vec::Constant(1, -1), Vec::Constant(1, 1), Q, o).uses_sparse());
  o.sparse_threshold = 101;
  EXPECT_FALSE(PassiveCost<double>(ms.A, B, ms.B, Vec::Constant(1, -1), Vec::Constant(1, 1), Q, o).uses_sparse());
}

TEST(OptimalPassiveCost, KroneckerSingularAndNonHurwitz) {
  const Mat A = (Mat(2, 2) << 0, 1, -1, 0).finished();  // eigenvalues +-i: lambda_i + lambda_j = 0
  EXPECT_THROW(solve_lyapunov_kronecker<double>(A, Mat::Identity(2, 2)), adastab::NotWellPosedError);
  const Oscillator os;
  Oscillator neg;
  neg.c0 = 0.5;  // c = 0.5 + u < 0 for u < -0.5
  const PassiveCost<double> cost(neg.A(), neg.B(), neg.Bz(), neg.umin(), neg.umax(), Mat::Identity(2, 2));
  EXPECT_TRUE(std::isinf(cost(Vec::Constant(1, -1.0))));
  EXPECT_THROW(cost.lyapunov_solution(Vec::Constant(1, -1.0)), adastab::NotWellPosedError);
  EXPECT_TRUE(std::isfinite(cost(Vec::Constant(1, 0.0))));
}

// Closed forms (Q = diag(1, 0), c = c0 + u): A'P + PA + Q = 0 gives
// p12 = 1/(2k), p22 = 1/(2ck), p11 = 1/(2c) + c/(2k). F2 = tr(P)/2 is minimal at
// c* = sqrt(k + 1), F1 with x0 = e1 at c* = sqrt(k), F1 with x0 = e2 at the upper bound.
TEST(OptimalPassive, SingleOscillatorClosedForms) {
  const Oscillator os;
  const Mat Q = (Mat(2, 2) << 1, 0, 0, 0).finished();
  const double k = os.k;
  auto check = [&](Opts o, double u_star, double J_star, const char* what) {
    o.xtol_abs = 1e-10;
    o.ftol_rel = 1e-15;
    const auto r = optimal_passive<double>(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), Q, o);
    std::printf("%s: u0 = %.10f (exact %.10f), cost %.14g (exact %.14g), %d evaluations, %s\n", what, r.u0(0),
                u_star, r.cost, J_star, r.evaluations, to_string(r.status));
    EXPECT_NEAR(r.u0(0), u_star, 1e-5) << what;
    EXPECT_NEAR(r.cost, J_star, 1e-12 * J_star) << what;
    EXPECT_EQ(r.status, OptimisationStatus::Converged) << what;
    EXPECT_LE(r.evaluations, o.max_evaluations);
    EXPECT_NEAR(r.u0_normalised(0), r.u0(0) / os.h, 1e-14);
  };
  auto p11 = [&](double c) { return 1 / (2 * c) + c / (2 * k); };
  auto p22 = [&](double c) { return 1 / (2 * c * k); };
  Opts o;
  o.criterion = PassiveCriterion::UnitSphereMean;
  double c = std::sqrt(k + 1);
  check(o, c - os.c0, (p11(c) + p22(c)) / 2, "F2 (3.92)");
  o.criterion = PassiveCriterion::InitialState;
  o.x0 = Vec::Unit(2, 0);
  c = std::sqrt(k);
  check(o, c - os.c0, p11(c), "F1 (3.89), x0 = e1");
  o.x0 = Vec::Unit(2, 1);
  c = os.c0 + os.h;
  check(o, os.h, p22(c), "F1 (3.89), x0 = e2 (bound)");

  // Every NLopt method and the random search find the F2 optimum.
  for (auto method : {PassiveSearchMethod::NloptSbplx, PassiveSearchMethod::NloptCobyla,
                      PassiveSearchMethod::FixedStepRandomSearch}) {
    Opts om;
    om.method = method;
    om.xtol_abs = 1e-10;
    om.ftol_rel = 1e-15;
    om.rs_min_step = 1e-9;
    const auto r = optimal_passive<double>(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), Q, om);
    const double cs = std::sqrt(k + 1);
    EXPECT_NEAR(r.u0(0), cs - os.c0, 1e-4) << static_cast<int>(method);
    EXPECT_NEAR(r.cost, (p11(cs) + p22(cs)) / 2, 1e-8) << static_cast<int>(method);
    EXPECT_EQ(r.status, OptimisationStatus::Converged) << r.message;
  }
}

double grid_min(const PassiveCost<double>& cost, int pts, Vec& arg) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < pts; ++i)
    for (int j = 0; j < pts; ++j) {
      const Vec uh = (Vec(2) << -1 + 2.0 * i / (pts - 1), -1 + 2.0 * j / (pts - 1)).finished();
      const double f = cost(cost.physical(uh));
      if (f < best) {
        best = f;
        arg = uh;
      }
    }
  return best;
}

TEST(OptimalPassive, NoWorseThanFineGridOnTwoParameterPlant) {
  const Chain ch;
  const Mat Q = Mat::Identity(4, 4);
  for (int crit = 0; crit < 3; ++crit) {
    Opts o;
    if (crit == 0) o.criterion = PassiveCriterion::UnitSphereMean;
    if (crit == 1) {
      o.criterion = PassiveCriterion::InitialState;
      o.x0 = (Vec(4) << 1, 0, 0, 0).finished();
    }
    if (crit == 2) {  // with a disturbance model and alpha shift
      o.criterion = PassiveCriterion::InitialState;
      o.F = (Mat(2, 2) << 0, 1, -0.5, 0).finished();
      o.C_z = (Mat(1, 2) << 1, 0).finished();
      o.alpha = -0.05;
      o.x0 = (Vec(6) << 0, 0, 0, 0, 1, 0).finished();
    }
    const PassiveCost<double> cost(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Q, o);
    Vec garg;
    const double g = grid_min(cost, 201, garg);
    const auto r = optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Q, o);
    Opts orr = o;
    orr.method = PassiveSearchMethod::FixedStepRandomSearch;
    orr.max_evaluations = 3000;
    const auto rr = optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Q, orr);
    std::printf("criterion %d: grid %.12g at (%.3f, %.3f); BOBYQA %.12g at (%.5f, %.5f) in %d evals (%s); "
                "random search %.12g in %d evals (%s)\n",
                crit, g, garg(0), garg(1), r.cost, r.u0_normalised(0), r.u0_normalised(1), r.evaluations,
                to_string(r.status), rr.cost, rr.evaluations, to_string(rr.status));
    EXPECT_LE(r.cost, g * (1 + 1e-12));
    EXPECT_LE(rr.cost, g * (1 + 1e-6));
    EXPECT_NEAR(r.cost, cost(r.u0), 1e-12 * r.cost);
    EXPECT_TRUE((r.u0.array() >= ch.umin.array()).all() && (r.u0.array() <= ch.umax.array()).all());
  }
}

TEST(OptimalPassive, InfeasibleRegionIsPenalisedNotAccepted) {
  // c = u in [-1, 1]: unstable for u < 0, marginal at the centre u = 0.
  Oscillator os;
  os.c0 = 0.0;
  os.h = 1.0;
  const Mat Q = Mat::Identity(2, 2);
  Opts o;
  EXPECT_THROW(optimal_passive<double>(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), Q, o),
               adastab::NotWellPosedError);
  o.start = Vec::Constant(1, 0.9);
  o.initial_step = 1.0;  // the first trial steps deep into the unstable half
  for (auto method : {PassiveSearchMethod::NloptBobyqa, PassiveSearchMethod::NloptCobyla,
                      PassiveSearchMethod::FixedStepRandomSearch}) {
    o.method = method;
    o.rs_step = 1.5;
    const auto r = optimal_passive<double>(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), Q, o);
    EXPECT_TRUE(std::isfinite(r.cost));
    EXPECT_GT(r.u0(0), 0.0);
    // Q = I: tr P = (k + 2 + 1/k)/(2c) + c/(2k), minimal at c* = k + 1 = 5 > 1: the bound.
    EXPECT_NEAR(r.u0(0), 1.0, 1e-4) << static_cast<int>(method);
  }
}

TEST(OptimalPassive, StatusAndEvaluationCap) {
  const Chain ch;
  Opts o;
  o.max_evaluations = 5;
  const auto r = optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Mat::Identity(4, 4), o);
  EXPECT_EQ(r.status, OptimisationStatus::MaxEvaluationsReached) << r.message;
  EXPECT_EQ(r.nlopt_code, 5);
  EXPECT_LE(r.evaluations, 5);
  o.method = PassiveSearchMethod::FixedStepRandomSearch;
  const auto rr = optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Mat::Identity(4, 4), o);
  EXPECT_EQ(rr.status, OptimisationStatus::MaxEvaluationsReached);
  EXPECT_EQ(rr.evaluations, 5);
  // Deterministic for a seed.
  const auto rr2 = optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Mat::Identity(4, 4), o);
  EXPECT_EQ(rr.u0, rr2.u0);
}

TEST(OptimalPassive, PassiveFromResult) {
  const Oscillator os;
  const auto r = optimal_passive<double>(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), Mat::Identity(2, 2));
  Passive<double> p(os.A(), os.B(), os.Bz(), os.umin(), os.umax(), r);
  const Vec x = Vec::Ones(2);
  EXPECT_EQ(p.update(Passive<double>::Input(0.0, x)), r.u0);
}

TEST(OptimalPassive, FloatInstantiationRuns) {
  const Oscillator os;
  const Eigen::MatrixXf A = os.A().cast<float>();
  std::vector<Eigen::MatrixXf> B{os.B()[0].cast<float>()};
  OptimalPassiveOptions<float> o;
  o.solver = KroneckerSolver::Sparse;
  o.xtol_abs = 1e-5f;
  o.ftol_rel = 1e-7f;
  const auto r = optimal_passive<float>(A, B, Eigen::MatrixXf::Zero(2, 1), os.umin().cast<float>(),
                                        os.umax().cast<float>(), Eigen::MatrixXf::Identity(2, 2), o);
  // Q = I: c* = k + 1 = 5 > 3, u* = 1.5 = the bound.
  EXPECT_NEAR(r.u0(0), 1.5f, 1e-3f);
}

TEST(OptimalPassive, Preconditions) {
  const Chain ch;
  const Mat Q = Mat::Identity(4, 4);
  auto run = [&](const Opts& o) { return optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Q, o); };
  auto expect_arg = [&](const Opts& o, const char* arg) {
    try {
      run(o);
      ADD_FAILURE() << "no throw for " << arg;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), arg) << e.what();
    }
  };
  // Plant.
  EXPECT_THROW(optimal_passive<double>(Mat::Ones(4, 3), ch.B, ch.Bz, ch.umin, ch.umax, Q), adastab::DimensionError);
  EXPECT_THROW(optimal_passive<double>(ch.A, {}, ch.Bz, Vec(), Vec(), Q), adastab::DimensionError);
  EXPECT_THROW(optimal_passive<double>(ch.A, {ch.B[0], Mat::Zero(3, 3)}, ch.Bz, ch.umin, ch.umax, Q),
               adastab::DimensionError);
  EXPECT_THROW(optimal_passive<double>(ch.A, ch.B, Mat::Zero(3, 1), ch.umin, ch.umax, Q), adastab::DimensionError);
  EXPECT_THROW(optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umax, ch.umin, Q), adastab::InvalidArgument);
  EXPECT_THROW(optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, -Q), adastab::InvalidArgument);
  EXPECT_THROW(optimal_passive<double>(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Mat::Identity(3, 3)),
               adastab::DimensionError);
  Mat An = ch.A;
  An(0, 0) = NAN;
  EXPECT_THROW(optimal_passive<double>(An, ch.B, ch.Bz, ch.umin, ch.umax, Q), adastab::InvalidArgument);
  // Options.
  Opts o;
  o.alpha = 0.1;
  expect_arg(o, "options.alpha");
  o = Opts();
  o.F = (Mat(2, 2) << 0.2, 1, -1, 0.2).finished();  // unstable: needs alpha < -0.2
  o.C_z = Mat::Ones(1, 2);
  o.alpha = -0.1;
  expect_arg(o, "options.alpha");
  o.C_z = Mat::Ones(2, 2);
  o.alpha = -0.3;
  expect_arg(o, "options.C_z");
  o = Opts();
  o.F = Mat::Ones(2, 3);
  expect_arg(o, "options.F");
  o = Opts();
  o.C_z = Mat::Ones(1, 2);
  expect_arg(o, "options.C_z");
  o = Opts();
  o.criterion = PassiveCriterion::InitialState;
  expect_arg(o, "options.x0");
  o.x0 = Vec::Zero(4);
  expect_arg(o, "options.x0");
  o = Opts();
  o.sparse_threshold = -1;
  expect_arg(o, "options.sparse_threshold");
  o = Opts();
  o.max_evaluations = 0;
  expect_arg(o, "options.max_evaluations");
  o = Opts();
  o.xtol_abs = -1;
  expect_arg(o, "options.xtol_abs");
  o = Opts();
  o.ftol_rel = NAN;
  expect_arg(o, "options.ftol_rel");
  o = Opts();
  o.initial_step = 0;
  expect_arg(o, "options.initial_step");
  o = Opts();
  o.infeasible_penalty = 1;
  expect_arg(o, "options.infeasible_penalty");
  o = Opts();
  o.rs_step = 3;
  expect_arg(o, "options.rs_step");
  o = Opts();
  o.rs_shrink = 0;
  expect_arg(o, "options.rs_shrink");
  o = Opts();
  o.rs_min_step = 0;
  expect_arg(o, "options.rs_min_step");
  o = Opts();
  o.rs_max_failures = -1;
  expect_arg(o, "options.rs_max_failures");
  o = Opts();
  o.start = Vec::Constant(2, 1.5);
  expect_arg(o, "options.start");
  o.start = Vec::Zero(3);
  expect_arg(o, "options.start");
  // Kronecker solver arguments.
  EXPECT_THROW(solve_lyapunov_kronecker<double>(Mat::Ones(2, 3), Mat::Identity(2, 2)), adastab::DimensionError);
  EXPECT_THROW(solve_lyapunov_kronecker<double>(-Mat::Identity(2, 2), (Mat(2, 2) << 1, 2, 0, 1).finished()),
               adastab::InvalidArgument);
  // PassiveCost's u.
  const PassiveCost<double> cost(ch.A, ch.B, ch.Bz, ch.umin, ch.umax, Q);
  EXPECT_THROW(cost(Vec::Zero(3)), adastab::DimensionError);
}

}  // namespace
