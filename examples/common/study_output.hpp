// examples/common/study_output.hpp -- what every study binary shares: checked
// name lists for --scenario/--controller, the output folder, the side-by-side
// table (measured next to the thesis' figure), and the --json summary
//   {"plant": "...", "settings": {...},
//    "runs": [{"scenario": "...", "controller": "...", "status": "...", "metrics": {...},
//              "fallback_rates": {"any": ..., "none": ..., "identification_not_ready": ..., ...}}]}
// whose names scripts rely on (every field: docs/output_format.md).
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

#include "adastab/simulate/diagnostics_record.hpp"
#include "adastab/simulate/faults.hpp"
#include "adastab/simulate/loop.hpp"

namespace adastab_examples {

/// A user error in the command line or the environment: printed without a
/// stack of context, exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Splits "a,b,c" and checks every name against `allowed`; "all" (or empty)
/// selects every allowed name, in the allowed order.
std::vector<std::string> select_names(const std::string& list, const std::vector<std::string>& allowed,
                                      const std::string& what);

/// Creates the output folder and proves it writable (a probe file), so that a
/// long run does not fail at its end.
std::filesystem::path prepare_output_dir(const std::string& dir);

/// One (scenario, controller) result.
struct Run {
  std::string scenario;
  std::string controller;
  std::map<std::string, double> metrics;  ///< NaN entries are written as null
  std::string status = "ok";              ///< "ok", or why the run stopped early
  /// Shares of the controller's updates under each law: "any" (a fallback
  /// law, whatever the reason) and one entry per FallbackReason key
  /// (adastab::to_key; "none" is the nominal law, the keys sum to 1).
  /// Empty: no "fallback_rates" field (a run without controller updates).
  std::map<std::string, double> fallback_rates;
};

/// The "fallback_rates" of a run from its simulation's diagnostics record.
std::map<std::string, double> fallback_rates(const adastab::simulate::FallbackShares& s);

/// The diagnostics columns every study CSV ends with (docs/output_format.md,
/// "Adaptive diagnostics columns"): ",ar_order,ar_order_1..,rho_z,rho_cl,
/// alpha,fallback_reason" and the values of row k. Rows beyond the record
/// (a run stopped before its first row) write the values of no model.
void write_diagnostics_header(std::ostream& os, const adastab::simulate::DiagnosticsRecord<double>& d);
void write_diagnostics_row(std::ostream& os, const adastab::simulate::DiagnosticsRecord<double>& d, Eigen::Index k);
/// The same columns followed by the fault columns ",faults,deadline_missed"
/// (the mask of the --fault entries active at t_k: bit i the i-th sensor
/// fault given, bit n_s + j the j-th actuator fault; 1 when the plant kept
/// the previous control), from a simulation.
void write_diagnostics_header(std::ostream& os, const adastab::simulate::SimulationResult<double>& r);
void write_diagnostics_row(std::ostream& os, const adastab::simulate::SimulationResult<double>& r, Eigen::Index k);

/// One --fault specification added to `into` (docs/faults.md):
///   sensor:<x|y|d><j>:<nan|stuck|bias=V|drift=V|noise=V>@<t0>[..<t1>]
///   actuator:u<j>:<loss|stuck[=V]|gain=V|limit=V>@<t0>[..<t1>]
///   deadline:miss=<p>[/<k>]     deadline:jitter=<f>
/// x, y, d: the state, output and disturbance measurements the controller
/// reads; channels count from 1; times in s, t1 exclusive (none: to the end).
/// @throws UsageError naming the specification and the token at fault.
void parse_fault(const std::string& spec, adastab::simulate::FaultSchedule<double>& into);
adastab::simulate::FaultSchedule<double> parse_faults(const std::vector<std::string>& specs);
/// The --fault help text of every study binary.
const char* fault_option_help();
/// Metrics of a run's faults, written when a fault acted: "fault_rows" (rows
/// with any entry active), "missed_deadlines" and "jittered_updates".
void add_fault_metrics(std::map<std::string, double>& m, const adastab::simulate::SimulationResult<double>& r);

/// An output file written under a temporary name (`path` + ".tmp", in the
/// same folder) and renamed onto `path` by commit(), so that a failed or
/// interrupted write never leaves a half-written file under the final name:
/// an existing file keeps its previous content until the rename. Destroyed
/// without commit() (an exception while writing), it removes the temporary.
/// @throws UsageError naming the file when it cannot be opened, written or
///         renamed.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::string path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  std::ostream& stream() { return f_; }
  /// Flushes, checks the stream, closes and renames the file into place.
  void commit();

 private:
  std::string path_, tmp_;
  std::ofstream f_;
  bool committed_ = false;
};

/// Writes the --json summary atomically (AtomicOutputFile), so a failed run
/// never leaves a half-written file.
void write_json_summary(const std::string& path, const std::string& plant, const std::vector<Run>& runs,
                        const nlohmann::json& settings = nlohmann::json::object());

/// A plain-text table with right-aligned numeric columns.
class Table {
 public:
  explicit Table(std::vector<std::string> header);
  void add(std::vector<std::string> row);
  void print(std::ostream& os) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// Number formatting for tables: 4 significant digits, "-" for not available.
std::string fmt(double v, int digits = 4);
std::string fmt(const std::optional<double>& v, int digits = 4);

/// "measured / thesis" ratio, "-" when the thesis gives no figure.
std::string ratio(double measured, const std::optional<double>& thesis);

}  // namespace adastab_examples
