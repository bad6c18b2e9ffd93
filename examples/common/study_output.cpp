// examples/common/study_output.cpp -- the output helpers every study shares
// (study_output.hpp): name lists, the output folder, the JSON summary, the
// side-by-side table and the number formatting.
#include "study_output.hpp"

namespace adastab_examples {

std::vector<std::string> select_names(const std::string& list, const std::vector<std::string>& allowed,
                                      const std::string& what) {
  if (list.empty() || list == "all") return allowed;
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (std::find(allowed.begin(), allowed.end(), item) == allowed.end()) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      throw UsageError("unknown " + what + " '" + item + "' (known: " + known + ")");
    }
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty()) throw UsageError("no " + what + " selected");
  return out;
}

std::filesystem::path prepare_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UsageError("output folder '" + dir + "' cannot be created: " + ec.message());
  const fs::path probe = fs::path(dir) / ".adastab_write_probe";
  {
    std::ofstream f(probe);
    if (!f) throw UsageError("output folder '" + dir + "' is not writable");
  }
  fs::remove(probe, ec);
  return fs::path(dir);
}

void write_json_summary(const std::string& path, const std::string& plant, const std::vector<Run>& runs,
                        const nlohmann::json& settings) {
  nlohmann::json j;
  j["plant"] = plant;
  j["settings"] = settings;
  j["runs"] = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [k, v] : r.metrics) m[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    nlohmann::json run = {{"scenario", r.scenario}, {"controller", r.controller}, {"status", r.status}, {"metrics", m}};
    if (!r.fallback_rates.empty()) run["fallback_rates"] = r.fallback_rates;
    j["runs"].push_back(std::move(run));
  }
  AtomicOutputFile out(path);
  out.stream() << j.dump(2) << "\n";
  out.commit();
}

AtomicOutputFile::AtomicOutputFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp"), f_(tmp_) {
  if (!f_) throw UsageError("cannot write '" + path_ + "' (cannot create '" + tmp_ + "')");
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  f_.close();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);  // nothing to report from a destructor
}

void AtomicOutputFile::commit() {
  f_.flush();
  if (!f_) throw UsageError("writing '" + path_ + "' failed (disk full or removed?)");
  f_.close();
  if (f_.fail()) throw UsageError("writing '" + path_ + "' failed when closing it");
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw UsageError("cannot write '" + path_ + "': " + ec.message());
  committed_ = true;
}

Table::Table(std::vector<std::string> header) : header_(std::move(header)) {}

void Table::add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

void Table::print(std::ostream& os) const {
  std::vector<std::size_t> w(header_.size(), 0);
  auto widen = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], r[i].size());
  };
  widen(header_);
  for (const auto& r : rows_) widen(r);
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string& c = i < r.size() ? r[i] : std::string();
      if (i == 0)
        os << std::left << std::setw(static_cast<int>(w[i])) << c;
      else
        os << "  " << std::right << std::setw(static_cast<int>(w[i])) << c;
    }
    os << "\n";
  };
  line(header_);
  std::size_t total = 0;
  for (auto x : w) total += x + 2;
  os << std::string(total > 2 ? total - 2 : 0, '-') << "\n";
  for (const auto& r : rows_) line(r);
}

std::string fmt(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

std::string fmt(const std::optional<double>& v, int digits) { return v ? fmt(*v, digits) : "-"; }

std::string ratio(double measured, const std::optional<double>& thesis) {
  if (!thesis || !std::isfinite(measured) || *thesis == 0) return "-";
  return fmt(measured / *thesis, 3);
}

std::map<std::string, double> fallback_rates(const adastab::simulate::FallbackShares& s) {
  std::map<std::string, double> out;
  if (s.updates <= 0) return out;
  out["any"] = s.fallback_share();
  for (int c = 0; c < adastab::fallback_reason_count; ++c) {
    const auto r = static_cast<adastab::FallbackReason>(c);
    out[adastab::to_key(r)] = s.share(r);
  }
  return out;
}

void write_diagnostics_header(std::ostream& os, const adastab::simulate::DiagnosticsRecord<double>& d) {
  for (const auto& n : d.column_names()) os << ',' << n;
}

void write_diagnostics_row(std::ostream& os, const adastab::simulate::DiagnosticsRecord<double>& d, Eigen::Index k) {
  if (k < d.size()) {
    for (Eigen::Index j = 0; j < d.columns(); ++j) os << ',' << d.table()(k, j);
    return;
  }
  // No row: order 0 on every channel, no model, no shift, nominal law.
  for (Eigen::Index j = 0; j < d.channels() + 3; ++j) os << ",0";
  os << ",1,0";
}

void write_diagnostics_header(std::ostream& os, const adastab::simulate::SimulationResult<double>& r) {
  write_diagnostics_header(os, r.diagnostics);
  os << ",faults,deadline_missed";
}

void write_diagnostics_row(std::ostream& os, const adastab::simulate::SimulationResult<double>& r, Eigen::Index k) {
  write_diagnostics_row(os, r.diagnostics, k);
  const auto i = static_cast<std::size_t>(k);
  if (k >= 0 && i < r.faults.size())
    os << ',' << r.faults.active[i] << ',' << int(r.faults.deadline_missed[i]);
  else
    os << ",0,0";
}

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double number(const std::string& spec, const std::string& token, const char* what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(token, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (token.empty() || used != token.size() || !std::isfinite(v))
    throw UsageError("--fault '" + spec + "': '" + token + "' is not a finite number (" + what + ")");
  return v;
}

}  // namespace

const char* fault_option_help() {
  return "inject a fault (repeatable; docs/faults.md): sensor:<x|y|d><j>:<nan|stuck|bias=V|drift=V|noise=V>@<t0>[..<t1>], "
         "actuator:u<j>:<loss|stuck[=V]|gain=V|limit=V>@<t0>[..<t1>], deadline:miss=<p>[/<k>], deadline:jitter=<f>; "
         "e.g. sensor:y5:nan@10 or actuator:u3:stuck@5..15";
}

void parse_fault(const std::string& spec, adastab::simulate::FaultSchedule<double>& into) {
  namespace sim = adastab::simulate;
  const auto parts = split(spec, ':');
  auto bad = [&](const std::string& token, const std::string& why) {
    return UsageError("--fault '" + spec + "': '" + token + "' " + why + " (see --help)");
  };
  if (parts.size() == 2 && parts[0] == "deadline") {
    const auto kv = split(parts[1], '=');
    if (kv.size() != 2) throw bad(parts[1], "must be miss=<p>[/<k>] or jitter=<f>");
    if (kv[0] == "miss") {
      const auto pk = split(kv[1], '/');
      const double p = number(spec, pk[0], "the probability");
      if (!(p >= 0 && p <= 1)) throw bad(pk[0], "must be a probability in [0, 1]");
      into.timing.missed_deadline_probability = p;
      if (pk.size() == 2) {
        const double k = number(spec, pk[1], "the samples held");
        if (!(k >= 1 && k == std::floor(k) && k < 1e6)) throw bad(pk[1], "must be a whole number of samples >= 1");
        into.timing.hold_samples = static_cast<int>(k);
      } else if (pk.size() > 2) {
        throw bad(kv[1], "must be <p> or <p>/<k>");
      }
      return;
    }
    if (kv[0] == "jitter") {
      const double f = number(spec, kv[1], "the jitter fraction of h");
      if (!(f >= 0 && f < 1)) throw bad(kv[1], "must be a fraction of h in [0, 1)");
      into.timing.jitter_fraction = f;
      return;
    }
    throw bad(kv[0], "is not a deadline fault (miss, jitter)");
  }
  if (parts.size() != 3 || (parts[0] != "sensor" && parts[0] != "actuator"))
    throw bad(parts[0], "must be sensor:<channel>:<kind>@<t0>[..<t1>], actuator:... or deadline:...");
  const bool sensor = parts[0] == "sensor";
  // Channel: a letter and a 1-based index.
  const std::string& ch = parts[1];
  if (ch.size() < 2) throw bad(ch, "must be a signal letter and a channel number, e.g. y5");
  const char letter = ch[0];
  if (sensor ? std::string("xyd").find(letter) == std::string::npos : letter != 'u')
    throw bad(ch, sensor ? "must start with x (state), y (output) or d (disturbance)" : "must start with u");
  const double jj = number(spec, ch.substr(1), "the channel");
  if (!(jj >= 1 && jj == std::floor(jj) && jj < 1e9)) throw bad(ch, "has a channel number that is not 1, 2, ...");
  const auto channel = static_cast<Eigen::Index>(jj) - 1;
  // Kind[=value]@t0[..t1]
  const auto at = split(parts[2], '@');
  if (at.size() != 2) throw bad(parts[2], "must be <kind>[=<value>]@<t0>[..<t1>]");
  const auto kv = split(at[0], '=');
  if (kv.size() > 2) throw bad(at[0], "has more than one '='");
  const std::string kind = kv[0];
  const bool has_value = kv.size() == 2;
  double start = 0, end = std::numeric_limits<double>::infinity();
  const std::size_t dots = at[1].find("..");
  if (dots == std::string::npos) {
    start = number(spec, at[1], "the start time");
  } else {
    start = number(spec, at[1].substr(0, dots), "the start time");
    end = number(spec, at[1].substr(dots + 2), "the end time");
    if (!(end > start)) throw bad(at[1], "must end after it starts");
  }
  if (sensor) {
    sim::SensorFault<double> f;
    f.signal = letter == 'x' ? sim::SensorSignal::State : letter == 'y' ? sim::SensorSignal::Measurement
                                                                     : sim::SensorSignal::Disturbance;
    f.channel = channel;
    f.start = start, f.end = end;
    if (kind == "nan" || kind == "stuck") {
      if (has_value) throw bad(at[0], "takes no value");
      f.kind = kind == "nan" ? sim::SensorFaultKind::Dropout : sim::SensorFaultKind::Stuck;
    } else if (kind == "bias" || kind == "drift" || kind == "noise") {
      if (!has_value) throw bad(at[0], "needs a value, e.g. " + kind + "=0.1");
      f.value = number(spec, kv[1], "the fault's value");
      f.kind = kind == "bias" ? sim::SensorFaultKind::Bias
               : kind == "drift" ? sim::SensorFaultKind::Drift : sim::SensorFaultKind::NoiseBurst;
      if (kind == "noise" && f.value < 0) throw bad(kv[1], "must be a standard deviation >= 0");
    } else {
      throw bad(kind, "is not a sensor fault (nan, stuck, bias, drift, noise)");
    }
    into.sensors.push_back(f);
  } else {
    sim::ActuatorFault<double> f;
    f.channel = channel;
    f.start = start, f.end = end;
    if (kind == "loss") {
      if (has_value) throw bad(at[0], "takes no value");
      f.kind = sim::ActuatorFaultKind::Loss;
    } else if (kind == "stuck") {
      f.kind = sim::ActuatorFaultKind::Stuck;
      f.value = has_value ? number(spec, kv[1], "the stuck value") : std::numeric_limits<double>::quiet_NaN();
    } else if (kind == "gain" || kind == "limit") {
      if (!has_value) throw bad(at[0], "needs a value, e.g. " + kind + "=0.5");
      f.value = number(spec, kv[1], "the fault's value");
      f.kind = kind == "gain" ? sim::ActuatorFaultKind::GainLoss : sim::ActuatorFaultKind::ReducedLimit;
      if (kind == "gain" && !(f.value >= 0 && f.value <= 1)) throw bad(kv[1], "must be a remaining gain in [0, 1]");
      if (kind == "limit" && f.value < 0) throw bad(kv[1], "must be a limit >= 0");
    } else {
      throw bad(kind, "is not an actuator fault (loss, stuck, gain, limit)");
    }
    into.actuators.push_back(f);
  }
  if (into.sensors.size() + into.actuators.size() > 64) throw bad(spec, "is one fault too many (at most 64)");
}

adastab::simulate::FaultSchedule<double> parse_faults(const std::vector<std::string>& specs) {
  adastab::simulate::FaultSchedule<double> s;
  for (const auto& spec : specs) parse_fault(spec, s);
  return s;
}

void add_fault_metrics(std::map<std::string, double>& m, const adastab::simulate::SimulationResult<double>& r) {
  double rows = 0, jittered = 0;
  for (auto mask : r.faults.active) rows += mask != 0 ? 1.0 : 0.0;
  for (auto d : r.faults.jitter) jittered += d > 0 ? 1.0 : 0.0;
  const double missed = static_cast<double>(r.faults.missed_deadlines());
  if (rows == 0 && missed == 0 && jittered == 0) return;
  m["fault_rows"] = rows;
  m["missed_deadlines"] = missed;
  m["jittered_updates"] = jittered;
}

}  // namespace adastab_examples
