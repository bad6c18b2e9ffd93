// The ground-motion reader, the resampling and the thesis' excitations
// (adastab/io/ground_motion.hpp, thesis Sec. 5.2): double-only, compiled once.
#include "adastab/io/ground_motion.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace adastab {
namespace io {

namespace detail {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return std::string();
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(trim(cur));
  return out;
}

/// Parses a whole field as a double (strtod; "nan"/"inf" parse and are
/// reported as non-finite by the caller). false when it is not a number.
bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

std::string where(const std::string& path, int line) {
  return "'" + path + "', line " + std::to_string(line);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace
}  // namespace detail

double GroundMotionRecord::span() const { return size() > 0 ? time(size() - 1) - time(0) : 0.0; }

double SampledGroundMotion::peak() const { return size() > 0 ? acceleration.cwiseAbs().maxCoeff() : 0.0; }

double SampledGroundMotion::at(double t) const {
  if (size() == 0 || !(t >= 0.0)) return 0.0;
  const double s = t / dt;
  const Eigen::Index last = size() - 1;
  if (s >= double(last)) return s <= double(last) + 1e-9 ? acceleration(last) : 0.0;
  const Eigen::Index k = static_cast<Eigen::Index>(std::floor(s));
  const double w = s - double(k);
  return (1.0 - w) * acceleration(k) + w * acceleration(k + 1);
}

std::function<void(double, Eigen::Ref<Eigen::VectorXd>)> SampledGroundMotion::as_disturbance() const {
  SampledGroundMotion copy = *this;
  return [copy](double t, Eigen::Ref<Eigen::VectorXd> z) { z(0) = copy.at(t); };
}

/// Reads a headerless or one-header-line numeric CSV into a dense matrix
/// (every row the same number of fields; '#' lines and blank lines skipped).
/// Used for the vendored 20x20 matrices. @throws InvalidArgument ("file").
Eigen::MatrixXd read_numeric_csv(const std::string& path, bool allow_header) {
  std::ifstream in(path);
  if (!in) throw InvalidArgument("file", "'" + path + "' cannot be opened");
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_no = 0;
  bool seen_data_or_header = false;
  std::size_t cols = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = detail::trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> f = detail::split_commas(t);
    std::vector<double> v(f.size());
    bool numeric = true;
    for (std::size_t j = 0; j < f.size(); ++j)
      if (!detail::parse_number(f[j], v[j])) numeric = false;
    if (!numeric) {
      if (!seen_data_or_header && allow_header) {
        seen_data_or_header = true;
        continue;
      }
      throw InvalidArgument("file", detail::where(path, line_no) + ": a field is not a number");
    }
    seen_data_or_header = true;
    for (double x : v)
      if (!std::isfinite(x)) throw InvalidArgument("file", detail::where(path, line_no) + ": non-finite value");
    if (rows.empty()) cols = v.size();
    if (v.size() != cols)
      throw InvalidArgument("file", detail::where(path, line_no) + ": " + std::to_string(v.size()) +
                                        " fields, expected " + std::to_string(cols));
    rows.push_back(std::move(v));
  }
  if (rows.empty()) throw InvalidArgument("file", "'" + path + "' has no numeric rows");
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < cols; ++j) M(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return M;
}

/// Reads and checks a two-column record (see the header comment).
/// @throws InvalidArgument ("file").
GroundMotionRecord read_ground_motion_csv(const std::string& path,
                                          const RecordReadOptions& options) {
  if (!(options.max_peak > 0.0)) throw InvalidArgument("options.max_peak", "must be > 0");
  std::ifstream in(path);
  if (!in) throw InvalidArgument("file", "'" + path + "' cannot be opened");
  std::vector<double> t, a;
  std::string line;
  int line_no = 0, first_line = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string s = detail::trim(line);
    if (s.empty() || s[0] == '#') continue;
    const std::vector<std::string> f = detail::split_commas(s);
    double tv = 0, av = 0;
    const bool numeric = f.size() == 2 && detail::parse_number(f[0], tv) && detail::parse_number(f[1], av);
    if (!numeric) {
      bool all_text = true;  // a header has no numeric field
      for (const auto& x : f) {
        double d;
        if (detail::parse_number(x, d)) all_text = false;
      }
      if (header_allowed && all_text) {
        header_allowed = false;
        continue;
      }
      if (f.size() != 2)
        throw InvalidArgument("file", detail::where(path, line_no) + ": " + std::to_string(f.size()) +
                                          " fields, expected 2 (time [s], acceleration [m/s^2])");
      throw InvalidArgument("file", detail::where(path, line_no) + ": a field is not a number ('" + f[0] +
                                        "', '" + f[1] + "')");
    }
    header_allowed = false;
    if (!std::isfinite(tv) || !std::isfinite(av))
      throw InvalidArgument("file", detail::where(path, line_no) + ": non-finite value (NaN or Inf)");
    if (!t.empty() && !(tv > t.back()))
      throw InvalidArgument("file", detail::where(path, line_no) + ": time " + detail::fmt(tv) +
                                        " s does not increase (previous sample at " + detail::fmt(t.back()) +
                                        " s)");
    if (t.empty()) first_line = line_no;
    t.push_back(tv);
    a.push_back(av);
  }
  (void)first_line;
  if (t.size() < 2)
    throw InvalidArgument("file", "'" + path + "' has " + std::to_string(t.size()) +
                                      " samples; a record needs at least 2");
  double peak = 0.0;
  std::size_t ipeak = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::abs(a[i]) > peak) peak = std::abs(a[i]), ipeak = i;
  if (peak > options.max_peak)
    throw InvalidArgument("file", "'" + path + "': peak |acceleration| " + detail::fmt(peak) + " at t = " +
                                      detail::fmt(t[ipeak]) + " s exceeds " + detail::fmt(options.max_peak) +
                                      " m/s^2 (" + detail::fmt(options.max_peak / standard_gravity) +
                                      " g): implausible units (expected m/s^2; cm/s^2 or mm/s^2?)");
  GroundMotionRecord r;
  r.name = path;
  r.time = Eigen::Map<const Eigen::VectorXd>(t.data(), Eigen::Index(t.size()));
  r.acceleration = Eigen::Map<const Eigen::VectorXd>(a.data(), Eigen::Index(a.size()));
  return r;
}

/// The record on the grid k h, k = 0..N, N = round(duration / h) (duration 0:
/// the whole record, N = floor(span / h)); linear interpolation (header).
/// @throws InvalidArgument (h, duration, a record that is not increasing or
/// not finite, a duration beyond the span without pad_with_zeros).
SampledGroundMotion resample(const GroundMotionRecord& r, double h, double duration,
                             bool pad_with_zeros) {
  if (!(std::isfinite(h) && h > 0.0)) throw InvalidArgument("h", "must be finite and > 0");
  if (!(std::isfinite(duration) && duration >= 0.0))
    throw InvalidArgument("duration", "must be finite and >= 0 (0 = the whole record)");
  if (r.time.size() < 2 || r.acceleration.size() != r.time.size())
    throw InvalidArgument("record", "needs at least 2 samples and as many accelerations as times");
  if (!r.time.allFinite() || !r.acceleration.allFinite())
    throw InvalidArgument("record", "must have finite entries");
  for (Eigen::Index i = 1; i < r.time.size(); ++i)
    if (!(r.time(i) > r.time(i - 1))) throw InvalidArgument("record", "time must be strictly increasing");
  const double span = r.span();
  const double tol = 1e-9 * h;
  Eigen::Index N;
  if (duration == 0.0) {
    N = static_cast<Eigen::Index>(std::floor(span / h + 1e-9));
  } else {
    if (duration > span + tol && !pad_with_zeros)
      throw InvalidArgument("duration", "= " + detail::fmt(duration) + " s exceeds the record's span " +
                                            detail::fmt(span) + " s ('" + r.name +
                                            "'); shorten it or pad with zeros");
    N = static_cast<Eigen::Index>(std::llround(duration / h));
  }
  SampledGroundMotion s;
  s.name = r.name;
  s.dt = h;
  s.acceleration.resize(N + 1);
  const double t0 = r.time(0);
  Eigen::Index j = 0;  // r.time(j) <= t < r.time(j+1)
  const Eigen::Index last = r.time.size() - 1;
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double t = t0 + double(k) * h;
    if (t > r.time(last) + tol) {
      s.acceleration(k) = 0.0;  // padding
      continue;
    }
    while (j + 1 < last && r.time(j + 1) <= t) ++j;
    const double ta = r.time(j), tb = r.time(j + 1);
    const double w = std::min(1.0, std::max(0.0, (t - ta) / (tb - ta)));
    s.acceleration(k) = (1.0 - w) * r.acceleration(j) + w * r.acceleration(j + 1);
  }
  return s;
}

/// read_ground_motion_csv + resample. @throws InvalidArgument.
SampledGroundMotion load_ground_motion(const std::string& path, double h, double duration,
                                       const RecordReadOptions& options,
                                       bool pad_with_zeros) {
  return resample(read_ground_motion_csv(path, options), h, duration, pad_with_zeros);
}

/// El Centro 1940 N-S, the thesis' 50 s (data/earthquakes/elcentro_1940_ns.csv).
SampledGroundMotion el_centro_1940(const std::string& earthquakes_dir, double h,
                                   double duration) {
  SampledGroundMotion s = load_ground_motion(earthquakes_dir + "/elcentro_1940_ns.csv", h, duration);
  s.name = "El Centro 1940 N-S";
  return s;
}

/// Kobe 1995 (JMA) N-S, the thesis' 40 s (data/earthquakes/kobe_1995_ns.csv).
SampledGroundMotion kobe_1995(const std::string& earthquakes_dir, double h,
                              double duration) {
  SampledGroundMotion s = load_ground_motion(earthquakes_dir + "/kobe_1995_ns.csv", h, duration);
  s.name = "Kobe 1995 N-S";
  return s;
}

/// A(f) = (2/N) |sum_k a_k exp(-2 pi i f k dt)| (header). @throws InvalidArgument.
double amplitude_spectrum_at(const SampledGroundMotion& s, double f_hz) {
  if (!(std::isfinite(f_hz) && f_hz >= 0.0)) throw InvalidArgument("f_hz", "must be finite and >= 0");
  if (s.size() == 0) throw InvalidArgument("signal", "is empty");
  // Recurrence on the phasor, re-anchored every 256 samples against drift.
  std::complex<double> sum(0.0, 0.0);
  const double w = -2.0 * kPi * f_hz * s.dt;
  const std::complex<double> step(std::cos(w), std::sin(w));
  std::complex<double> ph(1.0, 0.0);
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (k % 256 == 0) ph = std::complex<double>(std::cos(w * double(k)), std::sin(w * double(k)));
    sum += s.acceleration(k) * ph;
    ph *= step;
  }
  return 2.0 * std::abs(sum) / double(s.size());
}

/// A(f_j) for every f_j. @throws InvalidArgument.
Eigen::VectorXd amplitude_spectrum(const SampledGroundMotion& s, const Eigen::VectorXd& f_hz) {
  Eigen::VectorXd A(f_hz.size());
  for (Eigen::Index j = 0; j < f_hz.size(); ++j) A(j) = amplitude_spectrum_at(s, f_hz(j));
  return A;
}

/// a(k h) = sum_j a_j sin(2 pi f_j k h), k = 0..round(duration / h).
/// @throws InvalidArgument (sizes, non-finite, f < 0, h <= 0, duration <= 0).
SampledGroundMotion polyharmonic(const Eigen::VectorXd& f_hz, const Eigen::VectorXd& amplitudes,
                                 double duration, double h, std::string name) {
  if (f_hz.size() == 0 || f_hz.size() != amplitudes.size())
    throw InvalidArgument("amplitudes", "must be non-empty and have one entry per frequency");
  if (!f_hz.allFinite() || (f_hz.array() < 0.0).any())
    throw InvalidArgument("f_hz", "must be finite and >= 0");
  if (!amplitudes.allFinite()) throw InvalidArgument("amplitudes", "must be finite");
  if (!(std::isfinite(h) && h > 0.0)) throw InvalidArgument("h", "must be finite and > 0");
  if (!(std::isfinite(duration) && duration > 0.0)) throw InvalidArgument("duration", "must be finite and > 0");
  const Eigen::Index N = static_cast<Eigen::Index>(std::llround(duration / h));
  SampledGroundMotion s;
  s.name = std::move(name);
  s.dt = h;
  s.acceleration = Eigen::VectorXd::Zero(N + 1);
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double t = double(k) * h;
    double v = 0.0;
    for (Eigen::Index j = 0; j < f_hz.size(); ++j) v += amplitudes(j) * std::sin(2.0 * kPi * f_hz(j) * t);
    s.acceleration(k) = v;
  }
  return s;
}

/// A single sine of amplitude a at f. @throws InvalidArgument.
SampledGroundMotion sine(double f_hz, double amplitude, double duration, double h) {
  return polyharmonic(Eigen::VectorXd::Constant(1, f_hz), Eigen::VectorXd::Constant(1, amplitude), duration, h,
                      "sine");
}

/// The thesis' periodic excitations: components at f_j with the amplitudes of
/// the reference's amplitude spectrum there, a_j = A_ref(f_j) (header).
/// @throws InvalidArgument.
SampledGroundMotion spectrum_matched_polyharmonic(const SampledGroundMotion& reference,
                                                  const Eigen::VectorXd& f_hz, double duration,
                                                  double h, std::string name) {
  return polyharmonic(f_hz, amplitude_spectrum(reference, f_hz), duration, h, std::move(name));
}

}  // namespace io
}  // namespace adastab
