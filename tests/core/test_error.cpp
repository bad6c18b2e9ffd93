// Every exception type of the library is declared in adastab/core/error.hpp,
// so that a consumer of adastab::core alone can catch any of them by type
// (this file includes nothing else of adastab).
#include "adastab/core/error.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace {
static_assert(std::is_base_of<std::invalid_argument, adastab::InvalidArgument>::value, "");
static_assert(std::is_base_of<adastab::InvalidArgument, adastab::DimensionError>::value, "");
static_assert(std::is_base_of<adastab::InvalidArgument, adastab::NotWellPosedError>::value, "");
static_assert(std::is_base_of<std::runtime_error, adastab::NumericalError>::value, "");
static_assert(std::is_base_of<std::runtime_error, adastab::IoError>::value, "");
static_assert(std::is_base_of<adastab::NumericalError, adastab::CvodeError>::value, "");

TEST(Error, IoErrorNamesThePathAndTheCause) {
  try {
    throw adastab::IoError("out/run.csv", "cannot open for writing: No such file or directory");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("out/run.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file"), std::string::npos) << what;
    EXPECT_EQ(dynamic_cast<const adastab::IoError&>(e).path(), "out/run.csv");
  }
}

TEST(Error, CvodeErrorIsANumericalErrorWithItsFlag) {
  try {
    throw adastab::CvodeError("CVode failed: too much work", -1);
  } catch (const adastab::NumericalError& e) {
    EXPECT_EQ(dynamic_cast<const adastab::CvodeError&>(e).flag(), -1);
    EXPECT_NE(std::string(e.what()).find("too much work"), std::string::npos);
  }
}
// A Riccati residual of 2.5e-16 is the figure that matters in the message
// (it read "relative residual 0.000000" before).
TEST(Error, NumericalErrorPrintsTheResidualInAnyMagnitude) {
  const adastab::NumericalError small("solve_care: too ill-conditioned", 2.5e-16, 3);
  EXPECT_NE(std::string(small.what()).find("relative residual 2.5e-16"), std::string::npos) << small.what();
  EXPECT_DOUBLE_EQ(small.residual(), 2.5e-16);
  const adastab::NumericalError large("did not converge", 0.125);
  EXPECT_NE(std::string(large.what()).find("relative residual 0.125"), std::string::npos) << large.what();
  const adastab::NumericalError none("no residual");
  EXPECT_EQ(std::string(none.what()).find("relative residual"), std::string::npos) << none.what();
}
}  // namespace
