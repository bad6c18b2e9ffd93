// The 20-storey building of Sec. 5.2 (plants/building20*.hpp): actuator static
// gain and the SM's static equilibrium (closed forms), the RM plant's
// Newmark-actuator stepping against the EXACT exponential of an equivalent
// shear building, the plant on the finite-element RM (allocation-free steps,
// state lift, timing), the Appendix A identification on the RM (Table A.1
// counterpart) and the RM-vs-SM El Centro comparison (Fig. A.2 counterpart),
// the thesis author's SM (Table A.1 values), the Kalman design data, the
// excitations, and the criteria J1-J8, J_x against hand-computed values.
#include "support/allocation_counter.hpp"  // counts every allocation of the process

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_identification.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/loop.hpp"
#include "adastab/structures/newmark.hpp"

namespace {

using adastab::DimensionError;
using adastab::InvalidArgument;
namespace pl = adastab::plants;
namespace st = adastab::structures;
namespace io = adastab::io;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Sparse = pl::ActuatedFrameModel::SparseMatrix;

const std::string kData = std::string(ADASTAB_SOURCE_DIR) + "/data";

const pl::Building20Model<double>& wasilewski() {
  static const pl::Building20Model<double> m = pl::load_wasilewski_sm(kData + "/benchmark20/wasilewski_20dof_model");
  return m;
}

const st::Benchmark20Frame& rm() {
  static const st::Benchmark20Frame f = st::build_benchmark20_frame(kData + "/benchmark20");
  return f;
}

// A shear building written as an "FE model": S = I, B_a = 6 Z2, p_g = -M 1.
pl::ActuatedFrameModel as_frame(const pl::Building20Model<double>& sm) {
  const Eigen::Index n = sm.floors();
  pl::ActuatedFrameModel f;
  f.M = sm.M.sparseView();
  f.K = sm.K.sparseView();
  f.C = sm.C.sparseView();
  f.floor_selector = Matrix::Identity(n, n).sparseView();
  f.actuator_matrix = (double(sm.actuator.per_storey) * pl::storey_force_operator(n)).sparseView();
  f.ground_load = -sm.M * Vector::Ones(n);
  return f;
}

double command(Eigen::Index k, Eigen::Index j) {  // a rough stroke command [m]: 11.6 Hz content, jumps every sample
  return 0.004 * std::sin(0.731 * double(k) + 1.3 * double(j)) + 0.002 * std::cos(0.117 * double(k * (j + 1)));
}
double smooth_command(Eigen::Index k, Eigen::Index j) {  // ZOH of a 0.3-1.5 Hz command (a controller's band)
  const double t = 0.01 * double(k);
  return 0.004 * std::sin(2 * M_PI * (0.3 + 0.06 * double(j)) * t + double(j));
}

TEST(Building20, ActuatorStaticGainAndTheSmEquilibrium) {
  const pl::HydraulicActuatorParameters a;
  EXPECT_NEAR(a.static_gain(), 5.813e9 / 1.621e3, 1e-6);
  EXPECT_NEAR(a.static_gain(), 3.5861e6, 1e2);
  // One storey with a spring k: f_a = g (u - q), k q = 6 f_a  =>  q = 6 g u / (k + 6 g).
  pl::Building20Model<double> one;
  one.M = Matrix::Constant(1, 1, 3e5);
  one.K = Matrix::Constant(1, 1, 6e7);
  one.C = Matrix::Constant(1, 1, 3e6);
  const double g = a.static_gain(), u = 0.01, q_exact = 6 * g * u / (6e7 + 6 * g);
  pl::ActuatedFramePlant p(as_frame(one), a);
  const Vector uu = Vector::Constant(1, u), z = Vector::Zero(1);
  for (int k = 0; k < 4000; ++k) p.advance(k * 0.01, 0.01, uu, z, z);
  EXPECT_NEAR(p.state()(0), q_exact, 1e-9 * q_exact);
  EXPECT_NEAR(p.actuator_force()(0), g * (u - q_exact), 1e-6 * g * u);
  // The 20-DOF SM's static equilibrium -A^-1 B u against the spring chain
  // (K + 6 g Z2 Z1) q = 6 g Z2 u.
  const auto& sm = wasilewski();
  const Matrix A = sm.A(), B = sm.B();
  Vector u20(20);
  for (int j = 0; j < 20; ++j) u20(j) = command(3, j);
  const Vector x = -A.partialPivLu().solve(B * u20);
  const Matrix Z1 = pl::drift_operator(20), Z2 = pl::storey_force_operator(20);
  const Vector q = (sm.K + 6 * g * Z2 * Z1).ldlt().solve(6 * g * Z2 * u20);
  EXPECT_LT((x.head(20) - q).norm(), 1e-9 * q.norm());
  EXPECT_LT(x.segment(20, 20).norm(), 1e-12);
  EXPECT_LT((sm.force_unit * x.tail(20) - g * (u20 - Z1 * q)).norm(), 1e-8 * sm.force_unit * x.tail(20).norm());
}

TEST(Building20, SmStateSpaceOutputsAbsoluteAccelerations) {
  const auto& sm = wasilewski();
  const Matrix A = sm.A(), Bz = sm.Bz(), C = sm.Cy();
  ASSERT_EQ(A.rows(), 60);
  ASSERT_EQ(sm.B().cols(), 20);
  ASSERT_EQ(C.rows(), 20);
  Vector x(60);
  for (int i = 0; i < 60; ++i) x(i) = std::sin(1.0 + i) * (i < 20 ? 0.01 : i < 40 ? 0.05 : 1e4);
  const double xg = 1.7;
  const Vector qdd = (A * x + Bz * xg).segment(20, 20);
  EXPECT_LT((C * x - (qdd.array() + xg).matrix()).norm(), 1e-12 * qdd.norm());
  // (A, B) controllable is the thesis' claim; here: Q of (5.49) is the energy.
  const Matrix Q = sm.energy_weight();
  EXPECT_NEAR(x.dot(Q * x), 0.5 * x.head(20).dot(sm.K * x.head(20)) + 0.5 * x.segment(20, 20).dot(sm.M * x.segment(20, 20)),
              1e-12 * x.dot(Q * x));
  EXPECT_EQ(sm.control_weight()(3, 3), 5e6);
  // LinearPlant of the SM: y equals C x.
  auto lp = sm.linear_plant();
  lp.set_state(x);
  Vector y(20);
  lp.output(0.0, Vector::Zero(20), Vector::Constant(1, xg), y);
  EXPECT_LT((y - C * x).norm(), 1e-12 * y.norm());
  // Kalman design data (5.45)-(5.48): the filter exists and its error dynamics are stable.
  const auto km = sm.kalman_model(0.01);
  EXPECT_EQ(km.W(5, 5), 1e-6);
  EXPECT_EQ(km.V(3, 3), 1.0);
  adastab::estimate::SteadyStateKalman<double> kf(km);
  EXPECT_LT(kf.estimator_spectral_radius(), 1.0);
  std::cout << "Kalman (5.46)-(5.48) on the author's SM: rho(Ad - L C) = " << kf.estimator_spectral_radius() << "\n";
  const auto lo = pl::building20_loop_options(sm, 50.0);
  EXPECT_TRUE(lo.sensor_delay);
  EXPECT_EQ(lo.sample_time, 0.01);
  EXPECT_EQ(lo.Q.rows(), 60);
}

TEST(Building20, ThesisAuthorsSmIsTableA1) {
  const auto& sm = wasilewski();
  const Vector k = pl::storey_values<double>(sm.K), c = pl::storey_values<double>(sm.C);
  // Table A.1 (printed to 5 digits).
  EXPECT_NEAR(sm.M(0, 0), 3.3642e5, 5);
  EXPECT_NEAR(sm.M(19, 19), 3.4095e5, 5);
  EXPECT_NEAR(k(0), 5.8212e7, 1e3);
  EXPECT_NEAR(k(1), 10.865e7, 1e4);
  EXPECT_NEAR(k(19), 3.399e7, 1e4);
  EXPECT_NEAR(c(0), 9.4115e6, 1e2);
  EXPECT_NEAR(c(1), 2.9099e2, 0.1);
  EXPECT_NEAR(c(17), 1.7492e2, 0.1);
  EXPECT_NEAR(sm.M.trace(), 5.7071e6, 1e2);  // "the sum of estimated masses equals 5.7071e6 kg"
  const Vector f = sm.natural_frequencies_hz();
  EXPECT_NEAR(f(0), 0.202920, 1e-6);  // natural_frequencies_Hz.csv
  EXPECT_NEAR(f(1), 0.569301, 1e-6);
}

TEST(Building20, FramePlantConvergesToTheExactShearBuilding) {
  // The RM plant's scheme on a model whose exact solution is known: the
  // author's SM as a 20-DOF "frame" vs the SM's exact ZOH/FOH LinearPlant,
  // El Centro + a command that jumps every sample, 10 s.
  const auto& sm = wasilewski();
  const io::SampledGroundMotion ec = io::el_centro_1940(kData + "/earthquakes", 0.01, 10.0);
  const double h = 0.01;
  const Eigen::Index N = ec.size() - 1;
  for (int rough = 1; rough >= 0; --rough) {
  auto cmd = [rough](Eigen::Index k, Eigen::Index j) { return rough ? command(k, j) : smooth_command(k, j); };
  auto exact = sm.linear_plant();
  exact.set_cost_weights(sm.energy_weight(), Matrix::Identity(20, 20));
  Matrix xe(N + 1, 60);
  double Je = 0;
  Vector u(20), z0(1), z1(1);
  xe.row(0).setZero();
  for (Eigen::Index k = 0; k < N; ++k) {
    for (int j = 0; j < 20; ++j) u(j) = cmd(k, j);
    z0(0) = ec.acceleration(k), z1(0) = ec.acceleration(k + 1);
    Je += exact.advance(k * h, h, u, z0, z1).state_cost;
    xe.row(k + 1) = exact.state().transpose();
  }
  std::printf("%s command:\n", rough ? "rough (11.6 Hz, jumps every sample)" : "smooth (0.3-1.5 Hz, held)");
  double prev = 0;
  for (int m : {1, 2, 4, 8}) {
    pl::ActuatedFramePlantOptions o;
    o.substeps = m;
    pl::ActuatedFramePlant p(as_frame(sm), sm.actuator, o);
    p.set_cost_weights(sm.energy_weight(), Matrix::Identity(20, 20));
    double err_q = 0, err_f = 0, Jp = 0, err_y = 0, ny = 0;
    Vector y(20), ye(20);
    for (Eigen::Index k = 0; k < N; ++k) {
      for (int j = 0; j < 20; ++j) u(j) = cmd(k, j);
      z0(0) = ec.acceleration(k), z1(0) = ec.acceleration(k + 1);
      Jp += p.advance(k * h, h, u, z0, z1).state_cost;
      err_q = std::max(err_q, (p.state().head(20) - xe.row(k + 1).head(20).transpose()).cwiseAbs().maxCoeff());
      err_f = std::max(err_f, (p.state().tail(20) - xe.row(k + 1).tail(20).transpose()).cwiseAbs().maxCoeff());
      p.output(0, u, z1, y);
      exact.set_state(xe.row(k + 1).transpose());
      exact.output(0, u, z1, ye);
      err_y = std::max(err_y, (y - ye).cwiseAbs().maxCoeff());
      ny = std::max(ny, ye.cwiseAbs().maxCoeff());
    }
    const double qmax = xe.leftCols(20).cwiseAbs().maxCoeff(), fmax = xe.rightCols(20).cwiseAbs().maxCoeff();
    std::printf("substeps %d: max|q err|/max|q| = %.3e, max|f_a err|/max|f_a| = %.3e, max|y err|/max|y| = %.3e, "
                "J_x rel err = %.3e\n",
                m, err_q / qmax, err_f / fmax, err_y / ny, std::abs(Jp - Je) / Je);
    EXPECT_LT(err_q / qmax, m == 1 ? 1e-3 : 5e-4);
    if (m > 1) {
      EXPECT_LT(err_q, 0.6 * prev);  // converges
    }
    if (m == 4) {
      EXPECT_LT(err_y / ny, rough ? 0.02 : 5e-3);
    }
    prev = err_q;
  }
  }
}

TEST(Building20, RmPlantStepsTheFrameWithoutAllocatingAndLiftsStates) {
  const st::Benchmark20Frame& f = rm();
  const auto damping = st::RayleighCoefficients<double>::thesis();
  pl::ActuatedFramePlant p = pl::make_building20_rm_plant(f, damping);
  EXPECT_EQ(p.state_size(), 60);
  EXPECT_EQ(p.output_size(), 20);
  EXPECT_EQ(p.dofs(), f.n_dofs());
  p.prepare(0.01);
  const Vector u = Vector::Constant(20, 0.001), z0 = Vector::Constant(1, 0.5), z1 = Vector::Constant(1, 0.7);
  p.advance(0.0, 0.01, u, z0, z1);
  {
    adastab::test::AllocationScope scope;
    for (int k = 1; k < 20; ++k) p.advance(0.01 * k, 0.01, u, z1, z1);
    EXPECT_EQ(scope.allocations(), 0);
  }
  EXPECT_EQ(p.factorisations(), 1);
  // The reduced state is the frame's floors.
  EXPECT_LT((p.state().head(20) - p.floor_displacement()).norm(), 1e-15);
  EXPECT_LT((1e6 * p.state().tail(20) - p.actuator_force()).norm(), 1e-9 * p.actuator_force().norm());
  // set_state lifts a 60-vector onto the frame: S d = q, S v = q', f_a kept.
  Vector x(60);
  for (int i = 0; i < 60; ++i) x(i) = (i < 20 ? 0.01 * (i + 1) : i < 40 ? -0.002 * (i - 19) : 1e-3 * (i - 40));
  p.set_state(x);
  EXPECT_LT((p.floor_displacement() - x.head(20)).norm(), 1e-12 * x.head(20).norm());
  EXPECT_LT((f.floor_selector * p.velocity() - x.segment(20, 20)).norm(), 1e-12 * x.segment(20, 20).norm());
  EXPECT_LT((p.actuator_force() - 1e6 * x.tail(20)).norm(), 1e-9 * p.actuator_force().norm());
  p.set_state(Vector::Zero(60));
  EXPECT_EQ(p.displacement().cwiseAbs().maxCoeff(), 0.0);
  // A partial step refactorises (counted), a bad model is rejected.
  p.advance(0, 0.004, u, z0, z0);
  EXPECT_EQ(p.factorisations(), 2);
  pl::ActuatedFrameModel bad = pl::building20_rm_model(f, damping);
  bad.actuator_matrix = bad.actuator_matrix * 2.0;
  EXPECT_NO_THROW(pl::ActuatedFramePlant(bad, pl::HydraulicActuatorParameters{}));
  bad.actuator_matrix = Sparse(f.n_dofs(), 20);
  EXPECT_THROW(pl::ActuatedFramePlant(bad, pl::HydraulicActuatorParameters{}), InvalidArgument);
  bad = pl::building20_rm_model(f, damping);
  bad.ground_load.resize(3);
  EXPECT_THROW(pl::ActuatedFramePlant(bad, pl::HydraulicActuatorParameters{}), DimensionError);
  pl::ActuatedFramePlantOptions o0;
  o0.substeps = 0;
  EXPECT_THROW(pl::make_building20_rm_plant(f, damping, {}, o0), InvalidArgument);
  pl::HydraulicActuatorParameters a0;
  a0.a3 = 0;
  EXPECT_THROW(pl::make_building20_rm_plant(f, damping, a0), InvalidArgument);
  // A one-sided actuator map (force on a floor without its reaction) is not symmetric.
  pl::ActuatedFrameModel one_sided = as_frame(wasilewski());
  one_sided.actuator_matrix = (6.0 * Matrix::Identity(20, 20)).sparseView();
  EXPECT_THROW(pl::ActuatedFramePlant(one_sided, pl::HydraulicActuatorParameters{}), InvalidArgument);
}

TEST(Building20, IdentificationOnTheRmAndTheElCentroComparison) {
  const st::Benchmark20Frame& f = rm();
  const auto damping = st::RayleighCoefficients<double>::thesis();
  const pl::ActuatedFrameModel model = pl::building20_rm_model(f, damping);
  const auto t0 = std::chrono::steady_clock::now();
  const pl::Building20Identification id = pl::identify_building20_sm(model);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Vector mf = pl::rm_floor_masses(f);
  const Vector rmf = pl::rm_natural_frequencies(f, 3);
  const pl::Building20Model<double> sm = id.model();
  const Vector smf = sm.natural_frequencies_hz();
  std::printf("identification (%.2f s): static fit %d it., status %d (%s), rel. residual %.3e\n", secs,
              id.static_fit.report.iterations, id.static_fit.report.status, id.static_fit.report.status_text.c_str(),
              id.static_fit.relative_residual);
  std::printf("  harmonic fit %d it., %d evals, status %d (%s), cost %.4e -> %.4e, rel. residual %.3e\n",
              id.harmonic_fit.report.iterations, id.harmonic_fit.report.function_evaluations,
              id.harmonic_fit.report.status, id.harmonic_fit.report.status_text.c_str(),
              id.harmonic_fit.report.initial_cost, id.harmonic_fit.report.final_cost, id.harmonic_fit.relative_residual);
  std::printf("  floor | mass [1e5 kg] (RM floor mass) | stiffness [1e7 N/m] | damping [N s/m]\n");
  for (int i = 0; i < 20; ++i)
    std::printf("  %2d | %.4f (%.4f) | %.4f | %.4e\n", i + 1, id.parameters.mass(i) / 1e5, mf(i) / 1e5,
                id.parameters.stiffness(i) / 1e7, id.parameters.damping(i));
  std::printf("  mass sum %.4e kg; RM floor masses %.4e kg; seismic masses L2..Roof %.4e kg\n", id.mass_sum(), mf.sum(),
              f.floor_seismic_masses.sum());
  std::printf("  SM frequencies %.4f %.4f %.4f Hz; RM %.4f %.4f %.4f Hz\n", smf(0), smf(1), smf(2), rmf(0), rmf(1),
              rmf(2));
  EXPECT_TRUE(id.static_fit.report.converged);
  EXPECT_TRUE(id.harmonic_fit.report.converged) << id.harmonic_fit.report.status_text;
  EXPECT_NEAR(id.mass_sum() / mf.sum(), 1.0, 0.1);
  EXPECT_NEAR(smf(0) / rmf(0), 1.0, 0.03);
  EXPECT_NEAR(smf(1) / rmf(1), 1.0, 0.12);  // a shear building cannot follow the frame's 2nd mode closely
  EXPECT_GT(id.parameters.mass.minCoeff(), 1e5);  // the prior keeps M well conditioned
  EXPECT_TRUE((id.parameters.stiffness.array() > 0).all());
  {
    adastab::estimate::SteadyStateKalman<double> kf(sm.kalman_model(0.01));
    std::printf("  Kalman (5.46)-(5.48) on the identified SM: rho(Ad - L C) = %.6f\n", kf.estimator_spectral_radius());
    EXPECT_LT(kf.estimator_spectral_radius(), 1.0);
  }

  // Fig. A.2 counterpart: the bare RM (Newmark, thesis damping) vs the bare
  // SMs (exact) under El Centro; floors 1, 10, 20 of the SM = L2, L11, Roof.
  const io::SampledGroundMotion ec = io::el_centro_1940(kData + "/earthquakes");
  const double h = ec.dt;
  const Eigen::Index N = ec.size() - 1;
  st::NewmarkAverageAcceleration nm(model.M, model.C, model.K, h);
  nm.set_output_selector(model.floor_selector);
  Matrix q_rm(N + 1, 20);
  q_rm.row(0).setZero();
  Vector load(model.K.rows());
  for (Eigen::Index k = 0; k < N; ++k) {
    load = ec.acceleration(k + 1) * model.ground_load;
    nm.step(load);
    q_rm.row(k + 1) = nm.output_displacement().transpose();
  }
  auto bare = [](const pl::Building20Model<double>& s) {
    Matrix A = Matrix::Zero(40, 40), Bz = Matrix::Zero(40, 1);
    A.topRightCorner(20, 20).setIdentity();
    A.bottomLeftCorner(20, 20) = -s.M.inverse() * s.K;
    A.bottomRightCorner(20, 20) = -s.M.inverse() * s.C;
    Bz.bottomRows(20).setConstant(-1.0);
    return adastab::simulate::LinearPlant<double>(A, Matrix::Zero(40, 0), Bz);
  };
  for (const pl::Building20Model<double>* s : {&sm, &wasilewski()}) {
    auto p = bare(*s);
    Matrix q(N + 1, 20);
    q.row(0).setZero();
    Vector z0(1), z1(1), none(0);
    for (Eigen::Index k = 0; k < N; ++k) {
      z0(0) = ec.acceleration(k), z1(0) = ec.acceleration(k + 1);
      p.advance(k * h, h, none, z0, z1);
      q.row(k + 1) = p.state().head(20).transpose();
    }
    std::printf("El Centro, bare structures, %s:\n", s == &sm ? "identified SM" : "author's SM");
    for (int fl : {0, 9, 19}) {
      const double prm = q_rm.col(fl).cwiseAbs().maxCoeff(), psm = q.col(fl).cwiseAbs().maxCoeff();
      const double nrm = (q.col(fl) - q_rm.col(fl)).norm() / q_rm.col(fl).norm();
      std::printf("  SM floor %2d: peak |q| RM %.4f m, SM %.4f m (%+.1f %%), ||q_SM - q_RM|| / ||q_RM|| = %.3f\n",
                  fl + 1, prm, psm, 100 * (psm - prm) / prm, nrm);
      if (s == &sm) {
        EXPECT_LT(nrm, 0.25) << "floor " << fl + 1;
      }
    }
  }
}

TEST(Building20, RmUnderElCentroWithPassiveActuatorsTimingAndCapacity) {
  const st::Benchmark20Frame& f = rm();
  pl::ActuatedFramePlant p = pl::make_building20_rm_plant(f, st::RayleighCoefficients<double>::thesis());
  const io::SampledGroundMotion ec = io::el_centro_1940(kData + "/earthquakes");
  const auto& sm = wasilewski();
  p.set_cost_weights(sm.energy_weight(), Matrix::Identity(20, 20));
  p.prepare(ec.dt);
  const Vector u = Vector::Zero(20);
  Vector z0(1), z1(1);
  double roof = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  for (Eigen::Index k = 0; k + 1 < ec.size(); ++k) {
    z0(0) = ec.acceleration(k), z1(0) = ec.acceleration(k + 1);
    p.advance(k * ec.dt, ec.dt, u, z0, z1);
    roof = std::max(roof, std::abs(p.state()(19)));
  }
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("RM plant, El Centro 50 s, u = 0 (actuators hold their stroke): %.3f s CPU (%.1f us/step), %.3f s wall; "
              "peak roof %.4f m; peak |f_a| %.1f kN of %.0f kN\n",
              cpu, 1e6 * cpu / double(ec.size() - 1), wall, roof, p.peak_actuator_force() / 1e3,
              p.actuator().capacity / 1e3);
  EXPECT_GT(roof, 0.01);
  EXPECT_GT(p.peak_actuator_force(), 0.0);
}

TEST(Building20, RmPlantInTheSampledDataLoopUnderAnSmDesignedLqr) {
  // The engine drives the RM through the Plant interface; an LQR designed on
  // the author's SM ((5.49), (5.50), ZOH at h) and fed the RM's reduced state
  // lowers J_x against u = 0: the model mismatch is tolerated, the record
  // feeds the criteria.
  const auto& sm = wasilewski();
  const auto d = adastab::discretize::zoh(sm.A(), sm.B(), 0.01);
  const auto lqr = adastab::linalg::solve_dare(d.Ad, d.Bd, sm.energy_weight() * 0.01, sm.control_weight() * 0.01);
  const io::SampledGroundMotion ec = io::el_centro_1940(kData + "/earthquakes", 0.01, 10.0);
  const Vector mf = pl::rm_floor_masses(rm());
  pl::Building20CriteriaData data;
  data.storey_heights = rm().storey_heights;
  data.floor_masses = mf;
  pl::Building20Criteria crit[2];
  for (int closed = 0; closed < 2; ++closed) {
    pl::ActuatedFramePlant p = pl::make_building20_rm_plant(rm(), st::RayleighCoefficients<double>::thesis());
    auto ctrl = adastab::simulate::FunctionController<double>::state_feedback(closed ? lqr.K : Matrix::Zero(20, 60));
    auto opt = pl::building20_loop_options(sm, 10.0);
    opt.show_progress = false;
    adastab::simulate::SampledDataLoop<double> loop(p, ctrl, opt);
    loop.set_disturbance(ec.as_disturbance());
    const auto res = loop.run();
    ASSERT_TRUE(res.completed()) << res.message;
    ASSERT_EQ(res.record.size(), 1001);
    const pl::Building20Response r = pl::building20_response(res.record);
    crit[closed] = pl::building20_criteria(r, data);
    std::printf("%s: J1 %.4f m, J3 %.3f m/s^2, J4 %.4e N, J_x %.4e, ||u|| %.4e, peak f_a %.1f kN (plant %.1f kN)\n",
                closed ? "LQR (SM design) on the RM" : "u = 0", crit[closed].J[0], crit[closed].J[2],
                crit[closed].J[3], crit[closed].J_x, crit[closed].effort, crit[closed].peak_actuator_force / 1e3,
                p.peak_actuator_force() / 1e3);
  }
  EXPECT_LT(crit[1].J_x, crit[0].J_x);
  EXPECT_GT(crit[1].effort, 0.0);
}

TEST(Building20, ExcitationsOfTheStudy) {
  Vector f(10);
  f << 0.2623, 0.7530, 1.3004, 1.8320, 2.4125, 2.4784, 2.9592, 3.0167, 3.6484, 3.8928;
  const std::string q = kData + "/earthquakes";
  const auto ec = pl::building20_excitation("el_centro", q, f);
  const auto kb = pl::building20_excitation("kobe", q, f);
  const auto sn = pl::building20_excitation("sine", q, f);
  const auto ph = pl::building20_excitation("polyharmonic", q, f);
  EXPECT_NEAR(ec.duration(), 50.0, 1e-9);
  EXPECT_NEAR(kb.duration(), 40.0, 1e-9);
  EXPECT_NEAR(sn.duration(), 15.0, 1e-9);
  EXPECT_NEAR(ph.duration(), 40.0, 1e-9);
  const double a1 = io::amplitude_spectrum_at(ec, f(0));
  EXPECT_NEAR(sn.peak(), a1, 1e-3 * a1);  // a sine of El Centro's spectral amplitude at f1
  std::printf("spectrum-matched amplitudes: sine %.4f m/s^2 at %.4f Hz; polyharmonic peak %.4f m/s^2 "
              "(El Centro PGA %.3f)\n", a1, f(0), ph.peak(), ec.peak());
  EXPECT_THROW(pl::building20_excitation("hachinohe", q, f), InvalidArgument);
  EXPECT_THROW(pl::building20_excitation("polyharmonic", q, f.head(3)), InvalidArgument);
  EXPECT_NEAR(pl::building20_excitation("kobe", q, f, 0.01, 5.0).duration(), 5.0, 1e-12);
}

TEST(Building20, CriteriaAgainstHandComputedValues) {
  // Two floors, three instants, h = 0.5 s (hand-computable).
  pl::Building20Response r;
  r.time = Vector::LinSpaced(3, 0.0, 1.0);
  r.displacement.resize(3, 2);
  r.displacement << 0.0, 0.0, 0.1, 0.3, -0.2, -0.1;
  r.acceleration.resize(3, 2);
  r.acceleration << 1.0, 2.0, -3.0, 1.0, 0.0, -1.0;
  r.control.resize(3, 2);
  r.control << 1.0, 0.0, 0.0, 2.0, 9.0, 9.0;  // the last row is never applied
  r.actuator_force.resize(3, 2);
  r.actuator_force << 0.0, 1e5, -9.5e5, 0.0, 2e5, 3e5;
  r.energy = Vector(3);
  r.energy << 0.0, 2.0, 5.0;
  pl::Building20CriteriaData d;
  d.storey_heights = Vector(2);
  d.storey_heights << 5.0, 4.0;
  d.floor_masses = Vector(2);
  d.floor_masses << 2.0, 1.0;
  const pl::Building20Criteria c = pl::building20_criteria(r, d);
  // drifts: floor 1 = q1, floor 2 = q2 - q1: (0, 0.2, 0.1)
  EXPECT_DOUBLE_EQ(c.J[0], 0.3);
  EXPECT_DOUBLE_EQ(c.J[1], 0.2 / 4.0);                 // max(|q1|/5 = 0.04, |d2|/4 = 0.05)
  EXPECT_DOUBLE_EQ(c.J[2], 3.0);
  EXPECT_DOUBLE_EQ(c.J[3], 5.0);                       // shear = 2 a1 + a2 = (4, -5, -1)
  // trapezoid, h = 0.5: int q1^2 = 0.25 (0 + 2*0.01 + 0.04) = 0.015; q2: 0.25 (0 + 0.18 + 0.01) = 0.0475
  EXPECT_NEAR(c.J[4], std::sqrt(0.0475), 1e-15);
  // d1 = q1: sqrt(0.015)/5 = 0.0244949; d2: 0.25 (0 + 0.08 + 0.01) = 0.0225, sqrt/4 = 0.0375
  EXPECT_NEAR(c.J[5], std::sqrt(0.0225) / 4.0, 1e-15);
  // a1: 0.25 (1 + 18 + 0) = 4.75; a2: 0.25 (4 + 2 + 1) = 1.75
  EXPECT_NEAR(c.J[6], std::sqrt(4.75), 1e-14);
  EXPECT_NEAR(c.J[7], std::sqrt(0.25 * (16 + 50 + 1)), 1e-14);
  EXPECT_DOUBLE_EQ(c.J_x, 5.0);
  EXPECT_NEAR(c.effort, std::sqrt(0.5 * 1.0 + 0.5 * 4.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.peak_actuator_force, 9.5e5);
  EXPECT_FALSE(c.within_capacity());  // 950 kN > 897 kN
  // J_x from states and Q by the trapezoidal rule when no cumulative column.
  pl::Building20Response r2 = r;
  r2.energy.resize(0);
  r2.states = Matrix(3, 1);
  r2.states << 1.0, 2.0, 0.0;
  d.Q = Matrix::Constant(1, 1, 3.0);  // x'Qx = 3, 12, 0 -> 0.25 (3 + 24 + 0) = 6.75
  EXPECT_NEAR(pl::building20_criteria(r2, d).J_x, 6.75, 1e-15);
  // Normalisation to a reference (the adaptive run) and the Avg. row.
  pl::Building20Criteria ref = c;
  for (double& v : ref.J) v *= 2.0;
  ref.J_x *= 4.0;
  ref.effort *= 2.0;
  const pl::NormalisedCriteria n = pl::normalised(c, ref);
  EXPECT_DOUBLE_EQ(n.ratio(0), 0.5);
  EXPECT_DOUBLE_EQ(n.ratio(8), 0.25);
  EXPECT_NEAR(n.average, (8 * 0.5 + 0.25) / 9.0, 1e-15);
  EXPECT_NEAR(n.effort_squared_ratio, 0.25, 1e-15);
  // Errors.
  pl::Building20Response bad = r;
  bad.time(2) = 0.5;
  EXPECT_THROW(pl::building20_criteria(bad, d), InvalidArgument);
  bad = r;
  bad.acceleration.resize(3, 3);
  EXPECT_THROW(pl::building20_criteria(bad, d), DimensionError);
  pl::Building20CriteriaData dd = d;
  dd.storey_heights(0) = 0;
  EXPECT_THROW(pl::building20_criteria(r, dd), InvalidArgument);
  pl::Building20Criteria zero;
  EXPECT_THROW(pl::normalised(c, zero), InvalidArgument);
}

TEST(Building20, ThesisTablesAsData) {
  const auto& t = pl::thesis_criteria_tables();
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(pl::thesis_criteria_table("sine").value[3][2], 0.85829);
  EXPECT_EQ(pl::thesis_criteria_table("kobe").R_hinf, 2.6240e8);
  EXPECT_EQ(pl::thesis_criteria_table("el_centro").final_time, 50.0);
  EXPECT_THROW(pl::thesis_criteria_table("northridge"), InvalidArgument);
  // The printed Avg. is the mean of the nine rows for Tables 5.10, 5.11 and
  // Table 5.9's H-infinity column (not for Table 5.8, nor Table 5.9's LQG).
  auto mean = [](const pl::ThesisCriteriaTable& x, int col) {
    double s = 0;
    for (int i = 0; i < 9; ++i) s += x.value[std::size_t(i)][std::size_t(col)];
    return s / 9;
  };
  for (const char* sc : {"sine", "polyharmonic"})
    for (int col : {1, 2}) EXPECT_NEAR(mean(pl::thesis_criteria_table(sc), col), pl::thesis_criteria_table(sc).value[9][std::size_t(col)], 2e-4) << sc;
  EXPECT_NEAR(mean(pl::thesis_criteria_table("el_centro"), 2), 1.1922, 2e-4);
  EXPECT_GT(std::abs(mean(pl::thesis_criteria_table("kobe"), 1) - 1.1762), 0.05);
}

}  // namespace
