// examples/common/study_output.hpp -- what every study binary shares: checked
// name lists for --scenario/--controller, the output folder, the side-by-side
// table (measured next to the thesis' figure), and the --json summary
//   {"plant": "...", "runs": [{"scenario": "...", "controller": "...", "metrics": {...}}]}
// whose names scripts rely on (issue 6, item 5).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace adastab_examples {

/// A user error in the command line or the environment: printed without a
/// stack of context, exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Splits "a,b,c" and checks every name against `allowed`; "all" (or empty)
/// selects every allowed name, in the allowed order.
inline std::vector<std::string> select_names(const std::string& list, const std::vector<std::string>& allowed,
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

/// Creates the output folder and proves it writable (a probe file), so that a
/// long run does not fail at its end.
inline std::filesystem::path prepare_output_dir(const std::string& dir) {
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

/// One (scenario, controller) result.
struct Run {
  std::string scenario;
  std::string controller;
  std::map<std::string, double> metrics;  ///< NaN entries are written as null
  std::string status = "ok";              ///< "ok", or why the run stopped early
};

/// Writes the --json summary atomically (temporary file, then rename), so a
/// failed run never leaves a half-written file.
inline void write_json_summary(const std::string& path, const std::string& plant, const std::vector<Run>& runs,
                               const nlohmann::json& settings = nlohmann::json::object()) {
  nlohmann::json j;
  j["plant"] = plant;
  j["settings"] = settings;
  j["runs"] = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [k, v] : r.metrics) m[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    j["runs"].push_back({{"scenario", r.scenario}, {"controller", r.controller}, {"status", r.status}, {"metrics", m}});
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw UsageError("cannot write JSON summary '" + path + "'");
    f << j.dump(2) << "\n";
    if (!f) throw UsageError("writing JSON summary '" + path + "' failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw UsageError("cannot write JSON summary '" + path + "': " + ec.message());
}

/// A plain-text table with right-aligned numeric columns.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void print(std::ostream& os) const {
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

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// Number formatting for tables: 4 significant digits, "-" for not available.
inline std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}
inline std::string fmt(const std::optional<double>& v, int digits = 4) { return v ? fmt(*v, digits) : "-"; }

/// "measured / thesis" ratio, "-" when the thesis gives no figure.
inline std::string ratio(double measured, const std::optional<double>& thesis) {
  if (!thesis || !std::isfinite(measured) || *thesis == 0) return "-";
  return fmt(measured / *thesis, 3);
}

}  // namespace adastab_examples
