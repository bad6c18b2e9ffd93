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

}  // namespace adastab_examples
