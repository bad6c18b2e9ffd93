// The parts of the 20-storey building study (thesis Sec. 5.2; issue 7 item 7)
// under El Centro 1940 N-S, one iteration = one 10 ms sample (h = 0.01 s)
// unless stated:
//   Building20/RmPlantStep              ActuatedFramePlant::advance over one
//                                       sample (2553-DOF frame, 4 Newmark
//                                       substeps + the 120 actuators), the
//                                       adaptive controller's recorded control;
//   Building20/KalmanStep               estimate::SampledStateEstimator::step
//                                       (60 states, 20 accelerometers, one-
//                                       sample delay, Eqs. (5.46)-(5.48));
//   Building20/LqgUpdate                baseline::Lqg::update (the filter + a
//                                       20 x 60 gain; R = Table 5.6's R_LQG,
//                                       the cost does not depend on it);
//   Building20/ArLqrInfiniteOnEstimate  the adaptive controller's whole update:
//                                       EstimatedStateFeedback (Kalman) around
//                                       ArLqrInfinite (S = 750, n_max = 9,
//                                       S_min = 50, beta = 0.99, default
//                                       alpha policy), identifier window full;
//   Building20/ArLqrInfiniteWorstCase   the same update over one whole run
//                                       replayed from reset(): max / 99.9 %
//                                       of the per-update wall and thread-CPU
//                                       times (one iteration = one run);
//   Building20/ElCentroRun              one whole 50 s run (5000 samples) of RM
//                                       + Kalman + adaptive controller through
//                                       simulate::SampledDataLoop; one
//                                       iteration = one run.
// The measurement / ground-acceleration / control sequences replayed by the
// per-sample benchmarks are recorded once from a real closed-loop run (the
// same run as ElCentroRun) and replayed cyclically. Setup (RM assembly, SM
// identification by Appendix A, controller construction with its DARE grid)
// is done once, outside every timed loop. The construction mirrors
// examples/common/building20_study.hpp (which this file cannot include: it
// needs nlohmann_json).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "adastab/baseline/lqg.hpp"
#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/control/estimated_state_feedback.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/estimate/sampled_state_estimator.hpp"
#include "adastab/io/ground_motion.hpp"
#include "adastab/plants/building20.hpp"
#include "adastab/plants/building20_criteria.hpp"
#include "adastab/plants/building20_identification.hpp"
#include "adastab/plants/building20_rm_plant.hpp"
#include "adastab/simulate/function_controller.hpp"
#include "adastab/simulate/loop.hpp"

namespace {
namespace pl = adastab::plants;
namespace st = adastab::structures;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using Controller = adastab::AdaptiveController<double>;
using Esf = adastab::control::EstimatedStateFeedback<double>;

constexpr double kH = 0.01;

std::string data_dir() {
#ifdef ADASTAB_SOURCE_DIR
  return std::string(ADASTAB_SOURCE_DIR) + "/data";
#else
  return "data";
#endif
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The study's adaptive controller (building20_study.hpp, "ar_lqr_infinite").
std::unique_ptr<Esf> make_adaptive(const pl::Building20Model<double>& sm, const adastab::estimate::KalmanModel<double>& km) {
  adastab::identify::SlidingArOptions<double> id;
  id.capacity = 750;
  id.min_samples = 50;
  id.n_max = 9;
  adastab::control::ArLqrInfiniteOptions<double> o;
  o.identifier = {id};
  o.beta = 0.99;
  auto inner = std::make_unique<adastab::control::ArLqrInfinite<double>>(sm.A(), sm.B(), sm.Bz(), kH,
                                                                        sm.energy_weight(), sm.control_weight(5e6), o);
  adastab::control::EstimatedStateFeedbackOptions<double> eo;
  eo.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
  return std::make_unique<Esf>(std::move(inner), km, eo);
}

// Everything built once: RM, identified SM, Kalman model, El Centro, the
// adaptive controller, and the recorded closed-loop sequences.
struct Study {
  st::Benchmark20Frame rm;
  pl::ActuatedFrameModel rm_model;
  pl::Building20Model<double> sm;
  adastab::estimate::KalmanModel<double> kalman;
  adastab::io::SampledGroundMotion xg;
  pl::Building20CriteriaData criteria_data;
  std::unique_ptr<Esf> adaptive;
  // Recorded at the controller's inputs / output, sample k = row k.
  Mat y;   // (N x 20) the (delayed) accelerometer samples the controller got
  Mat z;   // (N x 1)  the ground-accelerometer sample it got
  Mat u;   // (N x 20) the control it returned
  Eigen::Index n = 0;
  double setup_s = 0, identification_s = 0, design_s = 0;
  // The recording run's own figures.
  double run_wall_s = 0, update_mean_us = 0, update_max_us = 0, worst_update_us = 0, J_x = 0, effort = 0,
         peak_force_kN = 0;

  Study()
      : rm(st::build_benchmark20_frame(data_dir() + "/benchmark20")),
        rm_model(pl::building20_rm_model(rm, st::RayleighCoefficients<double>::thesis())) {
    const auto t0 = std::chrono::steady_clock::now();
    sm = pl::identify_building20_sm(rm_model).model();
    identification_s = seconds_since(t0);
    kalman = sm.kalman_model(kH);
    const Vec f = pl::rm_natural_frequencies(rm, 10);
    xg = pl::building20_excitation("el_centro", data_dir() + "/earthquakes", f, kH);
    criteria_data.storey_heights = rm.storey_heights;
    criteria_data.floor_masses = pl::rm_floor_masses(rm);
    criteria_data.actuator_capacity = sm.actuator.capacity;
    const auto t1 = std::chrono::steady_clock::now();
    adaptive = make_adaptive(sm, kalman);
    design_s = seconds_since(t1);
    record();
    setup_s = seconds_since(t0);
    std::cerr << "building20 setup: identification " << identification_s << " s, adaptive controller design "
              << design_s << " s, recording run " << run_wall_s << " s (update mean/max " << update_mean_us << " / "
              << update_max_us << " us), J_x = " << J_x << " J s, ||u||_2 = " << effort << ", peak f_a "
              << peak_force_kN << " kN; total " << setup_s << " s\n";
  }

  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

  pl::ActuatedFramePlant make_plant() const {
    pl::ActuatedFramePlantOptions o;
    o.force_unit = sm.force_unit;
    return pl::ActuatedFramePlant(rm_model, sm.actuator, o);
  }

  adastab::simulate::LoopOptions<double> loop_options() const {
    auto o = pl::building20_loop_options(sm, xg.duration());
    o.show_progress = false;
    return o;
  }

  // One closed-loop run with a pass-through controller that records what the
  // adaptive controller receives and returns.
  void record() {
    const Eigen::Index rows = xg.size() + 2;
    y.setZero(rows, 20);
    z.setZero(rows, 1);
    u.setZero(rows, 20);
    Esf& c = *adaptive;
    Eigen::Index k = 0;
    adastab::simulate::FunctionController<double> rec(
        0, 20,
        [&](const adastab::ControllerInput<double>& in, Eigen::Ref<Vec> out) {
          const Vec& uk = c.update(in);
          out = uk;
          if (k < rows) {
            y.row(k) = in.measurement.transpose();
            z.row(k) = in.disturbance.transpose();
            u.row(k) = uk.transpose();
          }
          ++k;
        },
        1, 0, 20, "Recorder");
    auto plant = make_plant();
    plant.set_state(Vec::Zero(plant.state_size()));
    adastab::simulate::SampledDataLoop<double> loop(plant, rec, loop_options());
    loop.set_disturbance(xg.as_disturbance());
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = loop.run();
    run_wall_s = seconds_since(t0);
    if (!res.completed()) throw std::runtime_error("building20 recording run: " + res.message);
    n = std::min(k, rows);
    update_mean_us = res.update_time_mean_us;
    update_max_us = res.update_time_max_us;
    worst_update_us = c.diagnostics().worst_update_seconds * 1e6;
    const auto crit = pl::building20_criteria(pl::building20_response(res.record, pl::AccelerationKind::Absolute,
                                                                      sm.force_unit),
                                              criteria_data);
    J_x = crit.J_x;
    effort = crit.effort;
    peak_force_kN = crit.peak_actuator_force / 1e3;
  }
};

Study& study() {
  static Study s;
  return s;
}

void RmPlantStep(benchmark::State& state) {
  Study& s = study();
  auto plant = s.make_plant();
  plant.set_state(Vec::Zero(plant.state_size()));
  plant.prepare(kH);
  const Eigen::Index N = std::min<Eigen::Index>(s.n, s.xg.size() - 1);
  Vec uk(20), z0(1), z1(1);
  // Warm up into the strong motion (first 5 s), then replay cyclically.
  Eigen::Index k = 0;
  auto step = [&] {
    uk = s.u.row(k).transpose();
    z0(0) = s.xg.acceleration(k);
    z1(0) = s.xg.acceleration(k + 1);
    const auto c = plant.advance(double(k) * kH, kH, uk, z0, z1);
    benchmark::DoNotOptimize(c);
    if (++k == N) k = 0;
  };
  for (int i = 0; i < 500; ++i) step();
  for (auto _ : state) step();
  state.counters["peak_fa_kN"] = plant.peak_actuator_force() / 1e3;
  state.counters["dofs"] = double(plant.dofs());
}

void KalmanStep(benchmark::State& state) {
  Study& s = study();
  adastab::estimate::SampledStateEstimatorOptions<double> o;
  o.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
  adastab::estimate::SampledStateEstimator<double> est(s.kalman, o);
  Vec yk(20), up(20), zk(1);
  long long k = 0;
  auto step = [&] {
    const Eigen::Index i = Eigen::Index(k % s.n);
    yk = s.y.row(i).transpose();
    if (i > 0) up = s.u.row(i - 1).transpose(); else up.setZero();
    zk = s.z.row(i).transpose();
    const Vec& x = est.step(k, yk, up, zk);
    benchmark::DoNotOptimize(x.data());
    ++k;
  };
  for (int i = 0; i < 500; ++i) step();
  for (auto _ : state) step();
  state.counters["states"] = double(est.states());
}

void LqgUpdate(benchmark::State& state) {
  Study& s = study();
  const double rho = pl::thesis_criteria_table("el_centro").R_lqg;
  const Eigen::Index m = s.sm.floors();
  const auto cost = adastab::discretize::zoh_cost(s.sm.A(), s.sm.B(), s.sm.energy_weight(),
                                                  Mat(rho * Mat::Identity(m, m)), kH);
  adastab::baseline::LqgOptions<double> o;
  o.kalman.delay = adastab::estimate::MeasurementDelay::OneSample;
  o.lqr.N = cost.Nd;
  adastab::baseline::Lqg<double> lqg(s.kalman, cost.Qd, cost.Rd, o);
  long long k = 0;
  Vec yk(20), zk(1);
  auto step = [&] {
    const Eigen::Index i = Eigen::Index(k % s.n);
    yk = s.y.row(i).transpose();
    zk = s.z.row(i).transpose();
    const Vec& uk = lqg.update(adastab::ControllerInput<double>::output_feedback(double(k) * kH, yk, zk));
    benchmark::DoNotOptimize(uk.data());
    ++k;
  };
  for (int i = 0; i < 500; ++i) step();
  for (auto _ : state) step();
  state.counters["worst_us"] = lqg.diagnostics().worst_update_seconds * 1e6;
}

void ArLqrInfiniteOnEstimate(benchmark::State& state) {
  Study& s = study();
  Esf& c = *s.adaptive;
  c.reset();
  long long k = 0;
  // Row views must outlive update(): copy into fixed buffers.
  Vec yk(20), zk(1);
  auto step = [&] {
    const Eigen::Index i = Eigen::Index(k % s.n);
    yk = s.y.row(i).transpose();
    zk = s.z.row(i).transpose();
    const Vec& uk = c.update(adastab::ControllerInput<double>::output_feedback(double(k) * kH, yk, zk));
    benchmark::DoNotOptimize(uk.data());
    ++k;
  };
  // Fill the identifier's window (S = 750) and more: 10 s of El Centro.
  for (int i = 0; i < 1000; ++i) step();
  const long long f0 = c.diagnostics().fallback_count;
  for (auto _ : state) step();
  const auto& d = c.diagnostics();
  state.counters["nz"] = d.ar_order;
  state.counters["alpha"] = d.alpha;
  state.counters["fallbacks"] = double(d.fallback_count - f0);
  state.counters["worst_us"] = d.worst_update_seconds * 1e6;
}

// The worst case of the controller update over one whole run: the 5000
// recorded samples replayed once from reset() (as in a run), each update
// timed by the wall clock and by this thread's CPU clock (which excludes
// preemption by other processes on the shared machine). One iteration = one
// replay of the run; the counters are what matters.
void ArLqrInfiniteWorstCase(benchmark::State& state) {
  Study& s = study();
  Esf& c = *s.adaptive;
  std::vector<double> wall(std::size_t(s.n)), cpu(std::size_t(s.n));
  Vec yk(20), zk(1);
  for (auto _ : state) {
    c.reset();
    for (Eigen::Index i = 0; i < s.n; ++i) {
      yk = s.y.row(i).transpose();
      zk = s.z.row(i).transpose();
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_seconds();
      const Vec& uk = c.update(adastab::ControllerInput<double>::output_feedback(double(i) * kH, yk, zk));
      benchmark::DoNotOptimize(uk.data());
      cpu[std::size_t(i)] = (thread_cpu_seconds() - c0) * 1e6;
      wall[std::size_t(i)] = Study::seconds_since(t0) * 1e6;
    }
  }
  const auto iw = std::max_element(wall.begin(), wall.end()) - wall.begin();
  const auto ic = std::max_element(cpu.begin(), cpu.end()) - cpu.begin();
  std::vector<double> sorted = cpu;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double v : cpu) mean += v;
  state.counters["max_wall_us"] = wall[std::size_t(iw)];
  state.counters["max_wall_k"] = double(iw);
  state.counters["max_cpu_us"] = cpu[std::size_t(ic)];
  state.counters["max_cpu_k"] = double(ic);
  state.counters["p999_cpu_us"] = sorted[std::size_t(0.999 * double(sorted.size() - 1))];
  state.counters["mean_cpu_us"] = mean / double(cpu.size());
}

void ElCentroRun(benchmark::State& state) {
  Study& s = study();
  auto plant = s.make_plant();
  Esf& c = *s.adaptive;
  double wall = 0, cpu = 0, upd_max = 0, upd_mean = 0, worst = 0, J_x = 0;
  int runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    c.reset();
    plant.set_state(Vec::Zero(plant.state_size()));
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_seconds();
    adastab::simulate::SampledDataLoop<double> loop(plant, c, s.loop_options());
    loop.set_disturbance(s.xg.as_disturbance());
    const auto res = loop.run();
    cpu += thread_cpu_seconds() - c0;
    wall += Study::seconds_since(t0);
    if (!res.completed()) {
      state.SkipWithError(("run stopped: " + res.message).c_str());
      break;
    }
    upd_mean += res.update_time_mean_us;
    upd_max = std::max(upd_max, res.update_time_max_us);
    worst = std::max(worst, c.diagnostics().worst_update_seconds * 1e6);
    state.PauseTiming();
    J_x = pl::building20_criteria(pl::building20_response(res.record, pl::AccelerationKind::Absolute, s.sm.force_unit),
                                  s.criteria_data)
              .J_x;
    state.ResumeTiming();
    ++runs;
  }
  if (runs == 0) return;
  const double T = s.xg.duration();
  state.counters["wall_x_realtime"] = wall / runs / T;
  state.counters["cpu_x_realtime"] = cpu / runs / T;
  state.counters["upd_mean_us"] = upd_mean / runs;
  state.counters["upd_max_us"] = upd_max;
  state.counters["worst_us"] = worst;
  state.counters["J_x"] = J_x;
}

const bool registered = [] {
  benchmark::RegisterBenchmark("Building20/RmPlantStep", RmPlantStep)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Building20/KalmanStep", KalmanStep)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Building20/LqgUpdate", LqgUpdate)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Building20/ArLqrInfiniteOnEstimate", ArLqrInfiniteOnEstimate)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Building20/ArLqrInfiniteWorstCase", ArLqrInfiniteWorstCase)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  benchmark::RegisterBenchmark("Building20/ElCentroRun", ElCentroRun)->Unit(benchmark::kSecond)->Iterations(1);
  return true;
}();

}  // namespace
