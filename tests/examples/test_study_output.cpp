// The study binaries' shared output (examples/common/study_output.hpp): an
// output file is never left half-written (AtomicOutputFile: written under a
// temporary name, renamed into place on commit, the temporary removed when the
// writer fails), and the fallback rates of the JSON summary sum to one.
#include "common/study_output.hpp"

#include <gtest/gtest.h>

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

}  // namespace
