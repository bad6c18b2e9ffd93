// adastab/io/ground_motion.hpp -- ground-acceleration records and the
// excitations of the 20-storey building study (thesis Sec. 5.2, "Excitation
// signals", Figs. 5.25-5.28; issue 7 items 5 and 8).
//
// Records
// -------
//  A record file is a two-column CSV: time [s], horizontal ground acceleration
//  [m/s^2], one sample per line, comma-separated. An optional header line
//  (first non-blank line that is not two numbers) and '#' comment lines are
//  skipped; CRLF line ends are accepted. read_ground_motion_csv() checks, and
//  rejects with InvalidArgument (argument "file", the message naming the file
//  and the line):
//    * a line that does not have exactly two fields (wrong shape), or a field
//      that is not a number;
//    * a non-finite value (NaN, Inf);
//    * time that is not strictly increasing (non-monotonic or repeated);
//    * fewer than two samples;
//    * implausible units: a peak |a| above options.max_peak (default 5 g =
//      49.03 m/s^2; the strongest recorded ground motions peak near 3-4 g, so
//      a larger peak is a record in cm/s^2 (gal) or mm/s^2, not m/s^2).
//  Nothing is returned half-read: the record is built only after every line
//  passed. A record in g (peak below 1) cannot be told from a weak m/s^2
//  record; the caller converts (x standard_gravity) before.
//
// Resampling (resample(), load_ground_motion())
// --------------------------------------------
//  The simulation needs a(k h), k = 0..N, on the controller's grid h. The
//  record is read as the piecewise-linear function through its samples and
//  evaluated at t_first + k h (linear interpolation; the new time axis starts
//  at 0 at the record's first sample). For h a divisor of the record's step
//  (0.02 s -> h = 0.01 s) this is exact: the loop's first-order hold between
//  the new samples (simulate/loop.hpp) reproduces the record's own linear
//  interpolant. For h LARGER than the record step the interpolation
//  decimates without an anti-alias filter (high-frequency content aliases):
//  low-pass the record first if that matters. duration 0 = the whole record;
//  a duration beyond the record's span is an error unless pad_with_zeros.
//
// The thesis' excitations
// -----------------------
//  * El Centro 1940 N-S, 50 s, and Kobe 1995 N-S, 40 s: the primary files of
//    data/earthquakes/ (the thesis author's own inputs; m/s^2, dt = 0.02 s;
//    README there), el_centro_1940() / kobe_1995().
//  * A sine at the RM's first natural frequency (15 s) and a polyharmonic
//    signal of the RM's first ten natural frequencies (40 s), "selected in
//    such a way that the amplitude spectrum of these signals corresponds to
//    the amplitude spectrum of the El Centro earthquake" (Sec. 5.2). Reading
//    used (spectrum_matched_polyharmonic()): the single-sided amplitude
//    spectrum of a sampled signal a_k, k = 0..N-1, at frequency f is
//        A(f) = (2 / N) | sum_k a_k exp(-2 pi i f k dt) |,
//    the amplitude a sinusoid of frequency f would need to produce that
//    spectral value (A = a exactly for a sine of amplitude a over a whole
//    number of periods). Component j of the periodic signal gets amplitude
//    a_j = A_ElCentro(f_j), A evaluated at exactly f_j over the 50 s El
//    Centro excitation (a direct sum, not the nearest DFT bin). Components are
//    sines with zero phase, a(t) = sum_j a_j sin(2 pi f_j t), so a(0) = 0 (no
//    jump at the start). Their own spectra then show a_j at f_j up to the
//    leakage of a finite window (a 15 s sine at 0.262 Hz spans 3.9 periods).
//
// @throws adastab::InvalidArgument (argument "file") for every record error
//         above; InvalidArgument for h <= 0, duration < 0, a duration beyond
//         the record (without padding), frequencies / amplitudes of different
//         sizes or not finite, negative frequencies.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "adastab/core/error.hpp"

namespace adastab {
namespace io {

/// Standard gravity [m/s^2] (CGPM 1901).
constexpr double standard_gravity = 9.80665;
constexpr double kPi = 3.14159265358979323846;

/// A record as read: strictly increasing times and the accelerations there.
struct GroundMotionRecord {
  std::string name;               ///< file path or label
  Eigen::VectorXd time;           ///< [s], strictly increasing
  Eigen::VectorXd acceleration;   ///< [m/s^2]
  Eigen::Index size() const noexcept { return time.size(); }
  double span() const;            ///< t of the last sample - t of the first (0 when empty) [s]
};

/// A ground acceleration on the uniform grid t_k = k dt, k = 0..size()-1.
struct SampledGroundMotion {
  std::string name;
  double dt = 0.0;                ///< sample period [s]
  Eigen::VectorXd acceleration;   ///< a(k dt) [m/s^2]

  Eigen::Index size() const noexcept { return acceleration.size(); }
  /// t of the last sample [s].
  double duration() const noexcept { return size() > 0 ? dt * double(size() - 1) : 0.0; }
  /// max |a| [m/s^2].
  double peak() const;
  /// Linear interpolation between the samples; 0 before t = 0 and after duration().
  double at(double t) const;
  /// z(t) = at(t) as the SampledDataLoop's disturbance signal (n_z = 1).
  /// The callable holds a copy of the samples.
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>)> as_disturbance() const;
};

/// Checks of read_ground_motion_csv().
struct RecordReadOptions {
  double max_peak = 5.0 * standard_gravity;  ///< implausible-units threshold [m/s^2]
};

/// Reads a headerless or one-header-line numeric CSV into a dense matrix
/// (every row the same number of fields; '#' lines and blank lines skipped).
/// Used for the vendored 20x20 matrices. @throws InvalidArgument ("file").
Eigen::MatrixXd read_numeric_csv(const std::string& path, bool allow_header = true);

/// Reads and checks a two-column record (see the header comment).
/// @throws InvalidArgument ("file").
GroundMotionRecord read_ground_motion_csv(const std::string& path, const RecordReadOptions& options = {});

/// The record on the grid k h, k = 0..N, N = round(duration / h) (duration 0:
/// the whole record, N = floor(span / h)); linear interpolation (header).
/// @throws InvalidArgument (h, duration, a record that is not increasing or
/// not finite, a duration beyond the span without pad_with_zeros).
SampledGroundMotion resample(const GroundMotionRecord& r, double h, double duration = 0.0,
                             bool pad_with_zeros = false);

/// read_ground_motion_csv + resample. @throws InvalidArgument.
SampledGroundMotion load_ground_motion(const std::string& path, double h, double duration = 0.0,
                                       const RecordReadOptions& options = {}, bool pad_with_zeros = false);

/// El Centro 1940 N-S, the thesis' 50 s (data/earthquakes/elcentro_1940_ns.csv).
SampledGroundMotion el_centro_1940(const std::string& earthquakes_dir, double h = 0.01, double duration = 50.0);

/// Kobe 1995 (JMA) N-S, the thesis' 40 s (data/earthquakes/kobe_1995_ns.csv).
SampledGroundMotion kobe_1995(const std::string& earthquakes_dir, double h = 0.01, double duration = 40.0);

/// A(f) = (2/N) |sum_k a_k exp(-2 pi i f k dt)| (header). @throws InvalidArgument.
double amplitude_spectrum_at(const SampledGroundMotion& s, double f_hz);

/// A(f_j) for every f_j. @throws InvalidArgument.
Eigen::VectorXd amplitude_spectrum(const SampledGroundMotion& s, const Eigen::VectorXd& f_hz);

/// a(k h) = sum_j a_j sin(2 pi f_j k h), k = 0..round(duration / h).
/// @throws InvalidArgument (sizes, non-finite, f < 0, h <= 0, duration <= 0).
SampledGroundMotion polyharmonic(const Eigen::VectorXd& f_hz, const Eigen::VectorXd& amplitudes, double duration,
                                 double h, std::string name = "polyharmonic");

/// A single sine of amplitude a at f. @throws InvalidArgument.
SampledGroundMotion sine(double f_hz, double amplitude, double duration, double h);

/// The thesis' periodic excitations: components at f_j with the amplitudes of
/// the reference's amplitude spectrum there, a_j = A_ref(f_j) (header).
/// @throws InvalidArgument.
SampledGroundMotion spectrum_matched_polyharmonic(const SampledGroundMotion& reference,
                                                  const Eigen::VectorXd& f_hz, double duration, double h,
                                                  std::string name = "polyharmonic");

}  // namespace io
}  // namespace adastab
