// own_plant -- the tutorial's example (docs/tutorial.md): a user's own
// nonlinear plant wired into the engine with controllers taken by name from
// the registry.
//
// Plant: a hardening (Duffing) oscillator with an active force u and a
// harmonic ground force z(t),
//     q'' + 2 zeta w q' + w^2 q + eps q^3 = u + z(t).
// The controllers are designed on its linearisation at q = 0; the engine
// integrates the nonlinear plant with CVODE. The run prints the exact costs
// int x'Qx and int u'Ru of each controller and writes one CSV per controller.
//
//   own_plant [--out DIR] [--h H] [--duration T] [--check]
// --check makes the exit status say whether the physics holds (ctest): the
// LQR must cut the state cost of the uncontrolled run, and the adaptive
// AR-LQR (which identifies z online) must do at least as well as the LQR.
#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>
#include <string>

#include "adastab/control/ar_lqr_infinite.hpp"
#include "adastab/registry/registry.hpp"
#include "adastab/simulate/simulate.hpp"
#include "common/study_output.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Tutorial: your own plant with adastab's controllers (docs/tutorial.md)"};
  std::string out = "out/own_plant";
  double h = 0.02, duration = 20.0;
  bool check = false;
  app.add_option("--out", out, "output folder for the CSV files")->capture_default_str();
  app.add_option("--h", h, "sampling period [s]")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "simulated time [s]")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--check", check, "exit 1 unless the controllers behave as physics says");
  CLI11_PARSE(app, argc, argv);

  using Mat = Eigen::MatrixXd;
  using Vec = Eigen::VectorXd;
  namespace sim = adastab::simulate;
  try {
    adastab_examples::prepare_output_dir(out);

    // 1. The plant: parameters, nonlinear right-hand side, disturbance.
    const double w = 2.0, zeta = 0.02, eps = 0.5, z_amp = 1.0, z_freq = 1.9;
    auto f = [=](double, const sim::Plant<double>::ConstRef& x, const sim::Plant<double>::ConstRef& u,
                 const sim::Plant<double>::ConstRef& z, Eigen::Ref<Vec> dx) {
      dx(0) = x(1);
      dx(1) = -w * w * x(0) - 2 * zeta * w * x(1) - eps * x(0) * x(0) * x(0) + u(0) + z(0);
    };
    auto disturbance = [=](double t, Eigen::Ref<Vec> z) { z(0) = z_amp * std::sin(z_freq * t); };

    // 2. The design problem: the linearisation at q = 0 and the cost.
    adastab::ControlProblem<double> p;
    p.A = Mat(2, 2);
    p.A << 0, 1, -w * w, -2 * zeta * w;
    p.B = Mat(2, 1);
    p.B << 0, 1;
    p.Bz = p.B;  // the ground force enters like the actuator force
    p.Q = Mat::Identity(2, 2);
    p.R = 0.1 * Mat::Identity(1, 1);
    p.h = h;
    // The AR-LQR's option block, given by controller name.
    adastab::control::ArLqrInfiniteOptions<double> ar;
    auto& ident = ar.identifier;  // AR identification of z (Alg. 3.1)
    ident.resize(1);
    ident[0].n_max = 4;
    ident[0].capacity = 200;
    ident[0].min_samples = 40;
    p.options["ar_lqr_infinite"] = ar;

    const auto registry = adastab::default_registry<double>();
    adastab_examples::Table table({"controller", "J_x = int x'Qx", "E_u = int u'Ru", "max update [us]"});
    double Jx_open = 0, Jx_lqr = 0, Jx_ar = 0;
    for (const std::string name : {"none", "lqr", "ar_lqr_infinite"}) {
      // 3. A fresh plant per run, the controller by name, the loop.
      sim::NonlinearPlant<double> plant(2, 1, 1, f);
      Vec x0(2);
      x0 << 0.5, 0;
      plant.set_state(x0);
      std::unique_ptr<adastab::AdaptiveController<double>> c;
      if (name == "none")
        c = std::make_unique<sim::FunctionController<double>>(
            sim::FunctionController<double>::state_feedback(Mat::Zero(1, 2), "uncontrolled"));
      else
        c = registry.create(name, p);
      sim::LoopOptions<double> o;
      o.sample_time = h;
      o.end_time = duration;
      o.Q = p.Q;
      o.R = p.R;
      o.progress_label = name;
      sim::SampledDataLoop<double> loop(plant, *c, o);
      loop.set_disturbance(disturbance);
      const auto r = loop.run();
      if (!r.completed()) std::cerr << "own_plant: " << name << ": " << r.message << "\n";
      r.record.write_csv(out + "/" + name + ".csv");
      const auto J = sim::total_cost(r);
      table.add({name, adastab_examples::fmt(J.J_x), adastab_examples::fmt(J.E_u),
                 adastab_examples::fmt(1e6 * c->diagnostics().worst_update_seconds, 3)});
      (name == "none" ? Jx_open : name == "lqr" ? Jx_lqr : Jx_ar) = J.J_x;
    }
    table.print(std::cout);
    std::cout << "CSV time series in " << out << "/\n";
    if (check) {
      const bool ok = Jx_lqr < Jx_open && Jx_ar <= Jx_lqr * 1.0001;
      std::cout << (ok ? "own_plant: check passed" : "own_plant: check FAILED") << "\n";
      return ok ? 0 : 1;
    }
    return 0;
  } catch (const adastab_examples::UsageError& e) {
    std::cerr << "own_plant: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "own_plant: " << e.what() << "\n";
    return 1;
  }
}
