// examples/common/building20_study_output.cpp -- the building study's report
// (Tables 5.8-5.11 measured beside the thesis') and CSV files
// (building20_study.hpp, "Report, CSV").
#include "building20_study.hpp"

#include "adastab/plants/building20_criteria.hpp"

namespace adastab_examples {
namespace building {

std::optional<double> thesis_value(const std::string& scenario, const std::string& controller, int row) {
  int col = controller == "ar_lqr_infinite" ? 0 : controller == "lqg" ? 1 : controller == "hinf" ? 2 : -1;
  if (col < 0) return std::nullopt;
  for (const auto& t : pl::thesis_criteria_tables())
    if (scenario == t.scenario) return t.value[std::size_t(row)][std::size_t(col)];
  return std::nullopt;
}

void print_scenario_report(std::ostream& os, const std::vector<RunResult>& runs, const Settings& s) {
  if (runs.empty()) return;
  const std::string& sc = runs.front().scenario;
  const RunResult* ref = nullptr;
  for (const auto& r : runs)
    if (r.controller == "ar_lqr_infinite" && r.run.has_criteria) ref = &r;
  std::string title = sc;
  for (const auto& t : pl::thesis_criteria_tables())
    if (sc == t.scenario) title += std::string(" (thesis Table ") + t.table + ")";
  os << "\n== " << title << ": T = " << fmt(runs.front().run.sim.stop_time, 4) << " s, normalised to ar_lqr_infinite"
     << " (thesis value in brackets)\n";
  std::vector<std::string> header{"crit."};
  for (const auto& r : runs) header.push_back(r.controller);
  Table t(header);
  const auto& rows = pl::thesis_criteria_rows();
  for (int i = 0; i < 10; ++i) {
    std::vector<std::string> row{rows[std::size_t(i)]};
    for (const auto& r : runs) {
      std::string cell = "-";
      if (ref && r.run.has_criteria) {
        try {
          const auto n = pl::normalised(r.run.criteria, ref->run.criteria);
          const double v = i < 9 ? n.ratio(i) : n.average;
          cell = fmt(v, 4);
        } catch (const std::exception&) {
        }
      }
      const auto th = thesis_value(sc, r.controller, i);
      if (th) cell += " (" + fmt(*th, 4) + ")";
      row.push_back(cell);
    }
    t.add(row);
  }
  auto add_abs = [&](const std::string& label, auto get) {
    std::vector<std::string> row{label};
    for (const auto& r : runs) row.push_back(r.run.has_criteria ? fmt(get(r), 4) : "-");
    t.add(row);
  };
  add_abs("J_x [J s]", [](const RunResult& r) { return r.run.criteria.J_x; });
  add_abs("||u||_2 [m s^.5]", [](const RunResult& r) { return r.run.criteria.effort; });
  {
    std::vector<std::string> row{"||u||/||u_ad||"};
    for (const auto& r : runs)
      row.push_back(ref && r.run.has_criteria && ref->run.criteria.effort > 0
                        ? fmt(r.run.criteria.effort / ref->run.criteria.effort, 4)
                        : "-");
    t.add(row);
  }
  {
    std::vector<std::string> row{"R / I"};
    for (const auto& r : runs) {
      if (r.match)
        row.push_back(fmt(r.match->rho, 4) + " (" + fmt(r.match->rho_thesis, 4) + ")");
      else if (uses_estimator(r.controller))
        row.push_back(fmt(s.r, 4));
      else
        row.push_back("-");
    }
    t.add(row);
  }
  add_abs("peak f_a [kN]", [](const RunResult& r) { return r.run.criteria.peak_actuator_force / 1e3; });
  {
    std::vector<std::string> row{"within 897 kN"};
    for (const auto& r : runs) row.push_back(r.run.has_criteria ? (r.run.criteria.within_capacity() ? "yes" : "NO") : "-");
    t.add(row);
  }
  {
    std::vector<std::string> row{"upd mean/max [us]"};
    for (const auto& r : runs)
      row.push_back(fmt(r.run.sim.update_time_mean_us, 3) + " / " + fmt(r.run.sim.update_time_max_us, 3));
    t.add(row);
  }
  {
    std::vector<std::string> row{"plant step [us]"};
    for (const auto& r : runs) row.push_back(fmt(r.metrics.count("plant_step_mean_us") ? r.metrics.at("plant_step_mean_us") : detail::nan(), 3));
    t.add(row);
  }
  {
    std::vector<std::string> row{"wall [s]"};
    for (const auto& r : runs) row.push_back(fmt(r.wall_time_s, 3) + (r.match ? " (" + std::to_string(r.match->sm_evaluations) + " SM + " + std::to_string(r.match->rm_evaluations) + " RM runs)" : ""));
    t.add(row);
  }
  {
    std::vector<std::string> row{"status"};
    for (const auto& r : runs)
      row.push_back(r.status == "ok" ? "ok" : "STOPPED at " + fmt(r.run.sim.stop_time, 4) + " s");
    t.add(row);
  }
  t.print(os);
  for (const auto& r : runs) {
    if (r.match && !r.match->note.empty()) os << "  " << r.controller << " effort match: " << r.match->note << "\n";
    if (r.status != "ok") os << "  " << r.controller << " stopped early: " << r.status << " (partial results)\n";
  }
  // The thesis' claim: the adaptive controller has the lowest J_x at equal effort.
  if (ref) {
    bool lowest = true;
    for (const auto& r : runs)
      if (effort_matched(r.controller) && r.run.has_criteria && r.run.criteria.J_x < ref->run.criteria.J_x) lowest = false;
    os << "  lowest J_x(T) among ar_lqr_infinite, lqg, hinf: " << (lowest ? "ar_lqr_infinite (as the thesis)" : "NOT the adaptive controller") << "\n";
  }
}

void write_csv(const std::string& path, const RunResult& r, int stride, double force_unit) {
  AtomicOutputFile out(path);
  std::ostream& f = out.stream();
  const auto& rec = r.run.sim.record;
  const Eigen::Index nf = rec.output_size();
  f << "t,xg,q10,a10,q_roof,a_roof,J_x,u_norm2,fa_max_N";
  for (Eigen::Index j = 0; j < rec.input_size(); ++j) f << ",u" << (j + 1);
  write_diagnostics_header(f, r.run.sim);
  f << "\n" << std::setprecision(9);
  const auto t = rec.time();
  const auto X = rec.states();
  const auto Y = rec.outputs();
  const auto U = rec.inputs();
  const auto Z = rec.disturbances();
  const auto J = rec.state_cost();
  const Eigen::Index i10 = std::min<Eigen::Index>(9, nf - 1), iroof = nf - 1;
  double u2 = 0;
  for (Eigen::Index k = 0; k < rec.size(); ++k) {
    if (k > 0) u2 += (t(k) - t(k - 1)) * U.row(k - 1).squaredNorm();
    if (k % stride != 0 && k + 1 != rec.size()) continue;
    const double fa = nf > 0 ? force_unit * X.row(k).tail(nf).cwiseAbs().maxCoeff() : 0.0;
    f << t(k) << "," << Z(k, 0) << "," << X(k, i10) << "," << Y(k, i10) << "," << X(k, iroof) << "," << Y(k, iroof)
      << "," << J(k) << "," << u2 << "," << fa;
    for (Eigen::Index j = 0; j < U.cols(); ++j) f << "," << U(k, j);
    write_diagnostics_row(f, r.run.sim, k);
    f << "\n";
  }
  out.commit();
}

}  // namespace building
}  // namespace adastab_examples
