// The study binaries' shared output (examples/common/study_output.hpp): an
// output file is never left half-written (AtomicOutputFile: written under a
// temporary name, renamed into place on commit, the temporary removed when the
// writer fails), and the fallback rates of the JSON summary sum to one.
#include "common/study_output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {
namespace fs = std::filesystem;
using adastab_examples::AtomicOutputFile;
using adastab_examples::UsageError;

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path dir = fs::temp_directory_path() / "adastab_test_study_output";
  TempDir() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
};

TEST(AtomicOutputFile, CommitPutsTheWholeFileInPlaceAndLeavesNoTemporary) {
  TempDir t;
  const fs::path p = t.dir / "run.csv";
  {
    AtomicOutputFile out(p.string());
    out.stream() << "t,x\n0,1\n";
    EXPECT_FALSE(fs::exists(p));  // nothing under the final name before commit
    out.commit();
  }
  EXPECT_EQ(read(p), "t,x\n0,1\n");
  EXPECT_FALSE(fs::exists(t.dir / "run.csv.tmp"));
}

TEST(AtomicOutputFile, AFailedWriterLeavesThePreviousFileAndNoTemporary) {
  TempDir t;
  const fs::path p = t.dir / "run.csv";
  std::ofstream(p) << "previous\n";
  try {
    AtomicOutputFile out(p.string());
    out.stream() << "t,x\n0,";
    throw std::runtime_error("the run failed mid-write");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read(p), "previous\n");
  EXPECT_FALSE(fs::exists(t.dir / "run.csv.tmp"));
}

TEST(AtomicOutputFile, AnUnwritableFolderIsAUsageErrorNamingTheFile) {
  try {
    AtomicOutputFile out("/proc/adastab_not_writable/run.csv");
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/adastab_not_writable/run.csv"), std::string::npos) << e.what();
  }
}

TEST(StudyOutput, FallbackRatesSumToOneAndAnyIsOneMinusNone) {
  adastab::simulate::FallbackShares s;
  s.updates = 7;
  s.by_reason[0] = 4;
  s.by_reason[static_cast<int>(adastab::FallbackReason::IdentificationNotReady)] = 2;
  s.by_reason[static_cast<int>(adastab::FallbackReason::AlphaBelowMinimum)] = 1;
  s.fallback = 3;
  const auto r = adastab_examples::fallback_rates(s);
  ASSERT_EQ(r.size(), static_cast<std::size_t>(adastab::fallback_reason_count) + 1);
  double sum = 0;
  for (const auto& [k, v] : r)
    if (k != "any") sum += v;
  EXPECT_DOUBLE_EQ(sum, 1.0);
  EXPECT_DOUBLE_EQ(r.at("any"), 3.0 / 7.0);
  EXPECT_DOUBLE_EQ(r.at("alpha_below_minimum"), 1.0 / 7.0);
  EXPECT_TRUE(adastab_examples::fallback_rates(adastab::simulate::FallbackShares{}).empty());
}

TEST(FaultGrammar, EverySpecificationMapsToItsFault) {
  namespace sim = adastab::simulate;
  const auto f = adastab_examples::parse_faults(
      {"sensor:y5:nan@10", "sensor:x2:stuck@1..2.5", "sensor:d1:bias=0.3@0", "sensor:y1:drift=-2e-3@4",
       "sensor:x1:noise=0.05@3..4", "actuator:u3:stuck@5..15", "actuator:u1:stuck=0.2@1", "actuator:u2:loss@0.5",
       "actuator:u4:gain=0.25@2..3", "actuator:u5:limit=1e5@7", "deadline:miss=0.01/3", "deadline:jitter=0.2"});
  ASSERT_EQ(f.sensors.size(), 5u);
  ASSERT_EQ(f.actuators.size(), 5u);
  EXPECT_EQ(f.sensors[0].signal, sim::SensorSignal::Measurement);
  EXPECT_EQ(f.sensors[0].channel, 4);  // channels count from 1
  EXPECT_EQ(f.sensors[0].kind, sim::SensorFaultKind::Dropout);
  EXPECT_EQ(f.sensors[0].start, 10.0);
  EXPECT_TRUE(std::isinf(f.sensors[0].end));
  EXPECT_EQ(f.sensors[1].signal, sim::SensorSignal::State);
  EXPECT_EQ(f.sensors[1].kind, sim::SensorFaultKind::Stuck);
  EXPECT_EQ(f.sensors[1].end, 2.5);
  EXPECT_EQ(f.sensors[2].signal, sim::SensorSignal::Disturbance);
  EXPECT_EQ(f.sensors[2].kind, sim::SensorFaultKind::Bias);
  EXPECT_EQ(f.sensors[2].value, 0.3);
  EXPECT_EQ(f.sensors[3].kind, sim::SensorFaultKind::Drift);
  EXPECT_EQ(f.sensors[3].value, -2e-3);
  EXPECT_EQ(f.sensors[4].kind, sim::SensorFaultKind::NoiseBurst);
  EXPECT_EQ(f.actuators[0].kind, sim::ActuatorFaultKind::Stuck);
  EXPECT_TRUE(std::isnan(f.actuators[0].value));  // stuck at the last command
  EXPECT_EQ(f.actuators[0].channel, 2);
  EXPECT_EQ(f.actuators[1].value, 0.2);
  EXPECT_EQ(f.actuators[2].kind, sim::ActuatorFaultKind::Loss);
  EXPECT_EQ(f.actuators[3].kind, sim::ActuatorFaultKind::GainLoss);
  EXPECT_EQ(f.actuators[3].value, 0.25);
  EXPECT_EQ(f.actuators[4].kind, sim::ActuatorFaultKind::ReducedLimit);
  EXPECT_EQ(f.timing.missed_deadline_probability, 0.01);
  EXPECT_EQ(f.timing.hold_samples, 3);
  EXPECT_EQ(f.timing.jitter_fraction, 0.2);
}

TEST(FaultGrammar, ABadSpecificationNamesTheToken) {
  auto rejects = [](const std::string& spec, const std::string& token) {
    try {
      adastab_examples::parse_faults({spec});
      ADD_FAILURE() << spec << " accepted";
    } catch (const UsageError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("'" + spec + "'"), std::string::npos) << w;
      EXPECT_NE(w.find("'" + token + "'"), std::string::npos) << w;
    }
  };
  rejects("sensor:q5:nan@10", "q5");
  rejects("sensor:y0:nan@10", "y0");
  rejects("sensor:y5:nan", "nan");
  rejects("sensor:y5:melt@1", "melt");
  rejects("sensor:y5:bias@1", "bias");
  rejects("sensor:y5:nan=3@1", "nan=3");
  rejects("sensor:y5:nan@ten", "ten");
  rejects("sensor:y5:nan@5..2", "5..2");
  rejects("actuator:y1:loss@1", "y1");
  rejects("actuator:u1:gain=1.5@1", "1.5");
  rejects("actuator:u1:limit=-1@1", "-1");
  rejects("deadline:miss=2", "2");
  rejects("deadline:miss=0.1/0", "0");
  rejects("deadline:jitter=1", "1");
  rejects("deadline:late=1", "late");
  rejects("motor:u1:loss@1", "motor");
}

}  // namespace
