// The 20-storey building study (examples/building20, thesis Sec. 5.2) run
// through its study functions on a short El Centro record (4 s) with the
// finite-element RM as the plant, with assertions on the physics against
// references computed here:
//  * every controller (AR-LQR infinite and finite horizon on the Kalman
//    estimate, LQG, H-infinity) lowers J_x(T) below the uncontrolled
//    building's (u = 0, the same plant and record);
//  * the effort matching hits its target: the LQG's ||u||_2 on the RM is
//    within the match tolerance of the adaptive controller's, and the SM
//    stage's within its own; the reported effort equals sqrt(h sum u'u)
//    recomputed from the record (tune::control_effort_l2), J_x equals the
//    trapezoidal integral of x'Qx over the recorded states (to the plant's
//    substep resolution);
//  * the peak actuator force is finite, reported, and equals max |f_a| over
//    the recorded force states; the uncontrolled run spends no effort;
//  * the --json summary carries the names scripts rely on;
//  * bad settings and records are rejected (UsageError / InvalidArgument),
//    a diverging run stops with its partial record.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "adastab/tune/effort_matching.hpp"
#include "common/building20_study.hpp"

namespace {

using namespace adastab_examples;
using namespace adastab_examples::building;

Settings short_settings() {
  Settings s;
  s.data_dir = std::string(ADASTAB_SOURCE_DIR) + "/data";
  s.duration = 4;
  s.horizon = 300;
  s.show_progress = false;
  s.hinf_gamma_tolerance = 1e-2;
  return s;
}

const Building& building() {
  static const Building b(short_settings());
  return b;
}

// One shared run of the adaptive controller, the LQG (matched on the SM,
// refined on the RM) and the uncontrolled building.
const std::vector<RunResult>& el_centro_runs() {
  static const std::vector<RunResult> r = [] {
    Settings s = short_settings();
    s.effort_match = "rm";
    return run_scenario("el_centro", {"ar_lqr_infinite", "lqg", "uncontrolled"}, building(), s);
  }();
  return r;
}

const RunResult& find(const std::vector<RunResult>& runs, const std::string& c) {
  for (const auto& r : runs)
    if (r.controller == c) return r;
  ADD_FAILURE() << "no run " << c;
  return runs.front();
}

TEST(Building20Example, EveryControllerLowersTheEnergyBelowTheUncontrolledBuilding) {
  const auto& runs = el_centro_runs();
  ASSERT_EQ(runs.size(), 3u);
  const RunResult& unc = find(runs, "uncontrolled");
  ASSERT_TRUE(unc.run.has_criteria);
  EXPECT_EQ(unc.status, "ok");
  EXPECT_EQ(unc.run.criteria.effort, 0.0);
  const double jx0 = unc.run.criteria.J_x;
  ASSERT_GT(jx0, 0.0);
  for (const char* c : {"ar_lqr_infinite", "lqg"}) {
    const RunResult& r = find(runs, c);
    ASSERT_TRUE(r.run.has_criteria) << c;
    EXPECT_EQ(r.status, "ok") << c;
    EXPECT_LT(r.run.criteria.J_x, 0.8 * jx0) << c;
    EXPECT_LT(r.run.criteria.J[0], unc.run.criteria.J[0]) << c << ": peak floor displacement J1";
    std::printf("[building20] %s J_x %.4g (uncontrolled %.4g), ||u||_2 %.4g, peak f_a %.4g kN, update %.3g / %.3g us\n",
                c, r.run.criteria.J_x, jx0, r.run.criteria.effort, r.run.criteria.peak_actuator_force / 1e3,
                r.run.sim.update_time_mean_us, r.run.sim.update_time_max_us);
  }
  // The other two designs, each once on the same record.
  Settings s = short_settings();
  const auto xg = excitation("el_centro", building(), s);
  for (const auto& [c, rho] : std::vector<std::pair<std::string, double>>{{"ar_lqr_finite", 0.0}, {"hinf", 2e7}}) {
    const Simulation r = rm_run(c, building(), s, xg, c, rho);
    ASSERT_TRUE(r.has_criteria) << c;
    EXPECT_EQ(r.status, "ok") << c;
    EXPECT_LT(r.criteria.J_x, 0.8 * jx0) << c;
    std::printf("[building20] %s J_x %.4g, ||u||_2 %.4g, peak f_a %.4g kN\n", c.c_str(), r.criteria.J_x,
                r.criteria.effort, r.peak_force_N / 1e3);
  }
}

TEST(Building20Example, EffortMatchingHitsTheAdaptiveControllersEffort) {
  const auto& runs = el_centro_runs();
  const RunResult& ad = find(runs, "ar_lqr_infinite");
  const RunResult& lqg = find(runs, "lqg");
  ASSERT_TRUE(lqg.match.has_value());
  const Settings s = short_settings();
  const double target = ad.run.criteria.effort;
  ASSERT_GT(target, 0.0);
  EXPECT_DOUBLE_EQ(lqg.match->target, target);
  EXPECT_TRUE(lqg.match->converged) << lqg.match->note;
  EXPECT_LE(std::abs(lqg.run.criteria.effort / target - 1.0), s.match_tolerance);
  EXPECT_LE(std::abs(lqg.match->effort_sm / target - 1.0), 0.25 * s.match_tolerance);
  EXPECT_GE(lqg.match->rm_evaluations, 1);
  EXPECT_GT(lqg.match->rho, 0.0);
  std::printf("[building20] LQG rho %.5g (SM %.5g, Table 5.6 %.5g), RM effort ratio %.5f, %d SM + %d RM runs\n",
              lqg.match->rho, lqg.match->rho_sm, lqg.match->rho_thesis, lqg.run.criteria.effort / target,
              lqg.match->sm_evaluations, lqg.match->rm_evaluations);
  // A larger R spends less: the monotonicity match_effort relies on, on the SM.
  const auto xg = excitation("el_centro", building(), s);
  EXPECT_GT(sm_effort("lqg", building(), s, xg, 0.5 * lqg.match->rho),
            sm_effort("lqg", building(), s, xg, 2.0 * lqg.match->rho));
}

TEST(Building20Example, CriteriaAgreeWithTheRecord) {
  const RunResult& r = find(el_centro_runs(), "ar_lqr_infinite");
  const auto& rec = r.run.sim.record;
  const Settings s = short_settings();
  // effort: the held control, independent formula
  const Eigen::MatrixXd U = rec.inputs().topRows(rec.size() - 1).transpose();
  EXPECT_NEAR(r.run.criteria.effort, adastab::tune::control_effort_l2(U, s.h), 1e-9 * r.run.criteria.effort);
  // peak actuator force from the recorded force states (MN)
  const double fa = building().sm.force_unit * rec.states().rightCols(20).cwiseAbs().maxCoeff();
  EXPECT_NEAR(r.run.criteria.peak_actuator_force, fa, 1e-9 * fa);
  EXPECT_TRUE(std::isfinite(r.metrics.at("peak_actuator_force_N")));
  EXPECT_GT(r.metrics.at("peak_actuator_force_N"), 0.0);
  EXPECT_LT(r.metrics.at("peak_actuator_force_N"), 897e3);  // the thesis' R keeps the force within capacity
  // J_x by the trapezoidal rule on the samples (the plant integrates on 4 substeps)
  const Eigen::MatrixXd Q = building().sm.energy_weight();
  const Eigen::MatrixXd X = rec.states();
  const auto t = rec.time();
  double jx = 0;
  for (Eigen::Index k = 0; k + 1 < rec.size(); ++k)
    jx += 0.5 * (t(k + 1) - t(k)) * (X.row(k).dot(Q * X.row(k).transpose()) + X.row(k + 1).dot(Q * X.row(k + 1).transpose()));
  EXPECT_NEAR(r.run.criteria.J_x, jx, 0.01 * jx);
  // the update stays far below h
  EXPECT_LT(r.run.sim.update_time_mean_us, 0.1 * s.h * 1e6);
}

TEST(Building20Example, JsonSummaryHasTheSchemaNames) {
  const auto& runs = el_centro_runs();
  std::vector<adastab_examples::Run> out;
  for (const auto& r : runs) out.push_back(to_run(r));
  const auto dir = std::filesystem::temp_directory_path() / "adastab_test_building20";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "summary.json").string();
  write_json_summary(path, "building20", out, short_settings().to_json());
  std::ifstream f(path);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["plant"], "building20");
  ASSERT_EQ(j["runs"].size(), runs.size());
  for (const auto& r : j["runs"]) {
    EXPECT_EQ(r["scenario"], "el_centro");
    for (const char* k : {"J1", "J2", "J3", "J4", "J5", "J6", "J7", "J8", "J_x", "effort", "peak_actuator_force_N",
                          "update_time_mean_us", "update_time_max_us"})
      EXPECT_TRUE(r["metrics"].contains(k)) << k;
  }
  // the CSV the plot script reads
  const std::string csv = (dir / "run.csv").string();
  write_csv(csv, runs.front(), 10);
  std::ifstream c(csv);
  std::string header;
  std::getline(c, header);
  EXPECT_EQ(header.rfind("t,xg,q10,a10,q_roof,a_roof,J_x,u_norm2,fa_max_N,u1,", 0), 0u) << header;
  std::filesystem::remove_all(dir);
}

TEST(Building20Example, BadInputIsRejected) {
  auto bad = [](auto change) {
    Settings s = short_settings();
    change(s);
    EXPECT_THROW(s.validate(), UsageError);
  };
  bad([](Settings& s) { s.h = 0; });
  bad([](Settings& s) { s.h = -0.01; });
  bad([](Settings& s) { s.S = 9; });  // < n_max + 1
  bad([](Settings& s) { s.horizon = -1; });
  bad([](Settings& s) { s.duration = -1; });
  bad([](Settings& s) { s.sm = "ansys"; });
  bad([](Settings& s) { s.effort_match = "guess"; });
  bad([](Settings& s) { s.data_dir = "/nonexistent"; });
  EXPECT_NO_THROW(short_settings().validate());
  EXPECT_THROW(select_names("ar_lqr_infinite,lqr", controller_names(), "controller"), UsageError);
  EXPECT_THROW(excitation("el_centr", building(), short_settings()), UsageError);
  EXPECT_THROW(prepare_output_dir("/proc/adastab_not_writable/x"), UsageError);
  // records: implausible units (gal), NaN, non-monotonic time
  const auto dir = std::filesystem::temp_directory_path() / "adastab_test_building20_rec";
  std::filesystem::create_directories(dir);
  auto write = [&](const char* name, const char* text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  };
  Settings s = short_settings();
  s.record = write("gal.csv", "0,0\n0.01,120\n0.02,-340\n");
  EXPECT_THROW(excitation("record", building(), s), adastab::InvalidArgument);
  s.record = write("nan.csv", "0,0\n0.01,nan\n0.02,0.1\n");
  EXPECT_THROW(excitation("record", building(), s), adastab::InvalidArgument);
  s.record = write("time.csv", "0,0\n0.02,0.1\n0.01,0.1\n");
  EXPECT_THROW(excitation("record", building(), s), adastab::InvalidArgument);
  s.record.clear();
  EXPECT_THROW(excitation("record", building(), s), UsageError);
  s.record = write("ok.csv", "t,a\n0,0\n0.02,0.5\n0.04,-0.5\n0.06,0\n");
  s.duration = 0;
  const auto xg = excitation("record", building(), s);
  EXPECT_NEAR(xg.dt, 0.01, 1e-15);
  EXPECT_NEAR(xg.acceleration(1), 0.25, 1e-12);  // linear resampling to h
  std::filesystem::remove_all(dir);
}

TEST(Building20Example, ADivergingRunStopsWithItsPartialRecord) {
  Settings s = short_settings();
  s.divergence_threshold = 1e-3;  // 1 mm: reached within the first seconds of El Centro
  const auto xg = excitation("el_centro", building(), s);
  const Simulation r = rm_run("uncontrolled", building(), s, xg, "diverging", 0);
  EXPECT_NE(r.status, "ok");
  EXPECT_EQ(r.sim.status, adastab::simulate::SimulationStatus::Diverged);
  EXPECT_GT(r.sim.record.size(), 2);
  EXPECT_LT(r.sim.record.size(), 401);
  EXPECT_TRUE(r.has_criteria);  // the partial record is evaluated
}

}  // namespace
