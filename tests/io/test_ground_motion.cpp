// Ground-motion records and excitations (io/ground_motion.hpp): the vendored
// records against the numbers recomputed in data/earthquakes/README.md, the
// exact upsampling, the amplitude spectrum of a sine, and every bad-record error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "adastab/io/ground_motion.hpp"

namespace {

using adastab::InvalidArgument;
namespace io = adastab::io;

const std::string kQuakes = std::string(ADASTAB_SOURCE_DIR) + "/data/earthquakes";

std::string temp_file(const std::string& tag, const std::string& content) {
  const std::string p = "/tmp/adastab_gm_" + std::to_string(::getpid()) + "_" + tag + ".csv";
  std::ofstream(p) << content;
  return p;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GroundMotion, PrimaryRecordsMatchTheReadme) {
  const io::GroundMotionRecord ec = io::read_ground_motion_csv(kQuakes + "/elcentro_1940_ns.csv");
  ASSERT_EQ(ec.size(), 2502);
  EXPECT_DOUBLE_EQ(ec.time(0), 0.0);
  EXPECT_NEAR(ec.span(), 50.02, 1e-12);
  Eigen::Index ip;
  const double peak = ec.acceleration.cwiseAbs().maxCoeff(&ip);
  EXPECT_NEAR(peak, 3.417, 1e-12);  // README: +3.4170 m/s^2 at 2.14 s
  EXPECT_NEAR(ec.time(ip), 2.14, 1e-12);
  EXPECT_GT(ec.acceleration(ip), 0.0);

  const io::GroundMotionRecord kb = io::read_ground_motion_csv(kQuakes + "/kobe_1995_ns.csv");
  ASSERT_EQ(kb.size(), 7501);
  const double pk = kb.acceleration.cwiseAbs().maxCoeff(&ip);
  EXPECT_NEAR(pk, 8.1782, 1e-12);  // README: -8.1782 m/s^2 at 8.52 s
  EXPECT_NEAR(kb.time(ip), 8.52, 1e-12);
  EXPECT_LT(kb.acceleration(ip), 0.0);
}

TEST(GroundMotion, ThesisExcitationsAndExactUpsampling) {
  const io::GroundMotionRecord ec = io::read_ground_motion_csv(kQuakes + "/elcentro_1940_ns.csv");
  const io::SampledGroundMotion s = io::el_centro_1940(kQuakes);  // 50 s at 0.01 s
  ASSERT_EQ(s.size(), 5001);
  EXPECT_DOUBLE_EQ(s.dt, 0.01);
  EXPECT_NEAR(s.duration(), 50.0, 1e-12);
  for (Eigen::Index k = 0; k + 1 < 2500; ++k) {
    EXPECT_NEAR(s.acceleration(2 * k), ec.acceleration(k), 1e-12);
    EXPECT_NEAR(s.acceleration(2 * k + 1), 0.5 * (ec.acceleration(k) + ec.acceleration(k + 1)), 1e-12);
  }
  // Linear interpolation between samples, 0 outside the record.
  EXPECT_NEAR(s.at(0.005), 0.5 * (s.acceleration(0) + s.acceleration(1)), 1e-15);
  EXPECT_NEAR(s.at(50.0), s.acceleration(5000), 1e-15);
  EXPECT_EQ(s.at(50.5), 0.0);
  EXPECT_EQ(s.at(-1.0), 0.0);
  Eigen::VectorXd z(1);
  s.as_disturbance()(2.14, z);
  EXPECT_NEAR(z(0), 3.417, 1e-12);

  const io::SampledGroundMotion k = io::kobe_1995(kQuakes);
  EXPECT_EQ(k.size(), 4001);
  EXPECT_NEAR(k.peak(), 8.1782, 1e-12);  // the main pulse is inside the first 40 s
  // Whole record at its own step: identity.
  const io::SampledGroundMotion same = io::resample(ec, 0.02);
  ASSERT_EQ(same.size(), ec.size());
  EXPECT_NEAR((same.acceleration - ec.acceleration).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(GroundMotion, AmplitudeSpectrumOfSinesAndTheMatchedSignals) {
  // A sine of amplitude a over a whole number of periods has A(f) = a exactly.
  const double f = 0.25, a = 0.7, h = 0.01;
  io::SampledGroundMotion s = io::sine(f, a, 40.0, h);  // 10 periods; drop the repeated end sample
  s.acceleration.conservativeResize(s.size() - 1);
  EXPECT_NEAR(io::amplitude_spectrum_at(s, f), a, 1e-12);
  EXPECT_NEAR(io::amplitude_spectrum_at(s, 2 * f), 0.0, 1e-12);  // orthogonal bin
  EXPECT_NEAR(s.acceleration(25), a * std::sin(2 * M_PI * f * 0.25), 1e-14);

  const io::SampledGroundMotion ec = io::el_centro_1940(kQuakes);
  Eigen::VectorXd freqs(3);
  freqs << 0.2623, 0.7530, 1.3004;
  const Eigen::VectorXd A = io::amplitude_spectrum(ec, freqs);
  // Direct DFT sum at f (independent evaluation, no phasor recurrence).
  for (Eigen::Index j = 0; j < 3; ++j) {
    double re = 0, im = 0;
    for (Eigen::Index k = 0; k < ec.size(); ++k) {
      re += ec.acceleration(k) * std::cos(2 * M_PI * freqs(j) * k * ec.dt);
      im -= ec.acceleration(k) * std::sin(2 * M_PI * freqs(j) * k * ec.dt);
    }
    EXPECT_NEAR(A(j), 2 * std::hypot(re, im) / ec.size(), 1e-12 * A(j) + 1e-15);
    EXPECT_GT(A(j), 1e-3);
    EXPECT_LT(A(j), 1.0);
  }
  const io::SampledGroundMotion p = io::spectrum_matched_polyharmonic(ec, freqs, 40.0, h);
  ASSERT_EQ(p.size(), 4001);
  const double t = 12.34;
  double expect = 0;
  for (Eigen::Index j = 0; j < 3; ++j) expect += A(j) * std::sin(2 * M_PI * freqs(j) * t);
  EXPECT_NEAR(p.acceleration(1234), expect, 1e-12);
  EXPECT_EQ(p.acceleration(0), 0.0);
}

TEST(GroundMotion, HeaderlessCommentsAndCrlfAreRead) {
  const std::string p = temp_file("ok", "# a comment\r\n0, 0.1\r\n\r\n0.02,-0.2\r\n0.05,0.3\r\n");
  const io::GroundMotionRecord r = io::read_ground_motion_csv(p);
  ASSERT_EQ(r.size(), 3);
  EXPECT_DOUBLE_EQ(r.time(2), 0.05);
  EXPECT_DOUBLE_EQ(r.acceleration(1), -0.2);
  // Non-uniform record resampled to 0.01 s by linear interpolation.
  const io::SampledGroundMotion s = io::resample(r, 0.01);
  ASSERT_EQ(s.size(), 6);
  EXPECT_NEAR(s.acceleration(1), -0.05, 1e-12);
  EXPECT_NEAR(s.acceleration(3), -0.2 + (0.5 / 3.0) * 1.0, 1e-12);
  // Padding beyond the span only when asked.
  EXPECT_NE(error_of([&] { io::resample(r, 0.01, 0.1); }).find("exceeds the record's span"), std::string::npos);
  const io::SampledGroundMotion padded = io::resample(r, 0.01, 0.1, true);
  ASSERT_EQ(padded.size(), 11);
  EXPECT_EQ(padded.acceleration(10), 0.0);
  std::remove(p.c_str());
}

TEST(GroundMotion, BadRecordsGiveClearErrors) {
  struct Case {
    const char* tag;
    const char* content;
    const char* expect;
  };
  const Case cases[] = {
      {"shape", "time_s,accel\n0,0.1,7\n", "3 fields, expected 2"},
      {"one", "time_s,accel\n0\n", "1 fields, expected 2"},
      {"text", "time_s,accel\n0,0.1\n0.02,abc\n", "line 3: a field is not a number"},
      {"nan", "0,0.1\n0.02,nan\n", "line 2: non-finite value"},
      {"inf", "0,inf\n0.02,1\n", "line 1: non-finite value"},
      {"order", "0,0.1\n0.04,0.2\n0.02,0.3\n", "line 3: time 0.02 s does not increase"},
      {"repeat", "0,0.1\n0.02,0.2\n0.02,0.3\n", "does not increase"},
      {"short", "t,a\n0,0.1\n", "has 1 samples"},
      {"gal", "0,0\n0.02,341.7\n0.04,-10\n", "implausible units"},
      {"header2", "t,a\n0,1\nt,a\n", "line 3: a field is not a number"},
  };
  for (const Case& c : cases) {
    const std::string p = temp_file(c.tag, c.content);
    const std::string msg = error_of([&] { io::read_ground_motion_csv(p); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.tag << ": " << msg;
    EXPECT_NE(msg.find(p), std::string::npos) << c.tag << ": the message names the file";
    std::remove(p.c_str());
  }
  EXPECT_NE(error_of([] { io::read_ground_motion_csv("/nonexistent/x.csv"); }).find("cannot be opened"),
            std::string::npos);
  // The threshold is an option (a record of a 6 g shake-table test).
  const std::string p = temp_file("big", "0,0\n0.02,60\n");
  EXPECT_NO_THROW(io::read_ground_motion_csv(p, io::RecordReadOptions{10 * io::standard_gravity}));
  std::remove(p.c_str());

  const io::GroundMotionRecord r = io::read_ground_motion_csv(kQuakes + "/elcentro_1940_ns.csv");
  EXPECT_THROW(io::resample(r, 0.0), InvalidArgument);
  EXPECT_THROW(io::resample(r, 0.01, -1.0), InvalidArgument);
  EXPECT_THROW(io::kobe_1995(kQuakes, 0.01, 200.0), InvalidArgument);
  EXPECT_THROW(io::polyharmonic(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(3), 1.0, 0.01), InvalidArgument);
  EXPECT_THROW(io::polyharmonic(-Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), 1.0, 0.01), InvalidArgument);
  EXPECT_THROW(io::sine(1.0, 1.0, 0.0, 0.01), InvalidArgument);
  EXPECT_THROW(io::amplitude_spectrum_at(io::SampledGroundMotion{}, 1.0), InvalidArgument);
}

}  // namespace
