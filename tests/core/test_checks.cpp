// Argument checks: each throws the documented type and names the argument;
// tolerances are relative to the argument's scale.
#include "adastab/core/checks.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {
using Mat = Eigen::MatrixXd;

template <typename F>
std::string argument_of(F&& f) {
  try {
    f();
  } catch (const adastab::InvalidArgument& e) {
    return e.argument();
  }
  return "<no throw>";
}

TEST(Checks, FiniteNamesArgument) {
  Mat a = Mat::Identity(2, 2);
  EXPECT_NO_THROW(adastab::require_finite("A", a));
  a(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(argument_of([&] { adastab::require_finite("A", a); }), "A");
  a(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(adastab::require_finite("A", a), adastab::InvalidArgument);
}

TEST(Checks, SquareAndSize) {
  EXPECT_THROW(adastab::require_square("A", Mat(2, 3)), adastab::DimensionError);
  EXPECT_THROW(adastab::require_square("A", Mat(0, 0)), adastab::DimensionError);
  EXPECT_NO_THROW(adastab::require_square("A", Mat(0, 0), true));
  EXPECT_THROW(adastab::require_size("B", Mat(2, 3), 3, 2), adastab::DimensionError);
  EXPECT_NO_THROW(adastab::require_size("B", Mat(3, 2), 3, 2));
}

TEST(Checks, SymmetryIsScaleAware) {
  Mat q(2, 2);
  q << 1e12, 1e12 + 1e-2, 1e12, 3e12;   // asymmetry 1e-2 on entries of 1e12: roundoff
  EXPECT_NO_THROW(adastab::require_symmetric("Q", q));
  Mat p(2, 2);
  p << 1e-12, 2e-12, 1e-12, 3e-12;       // tiny entries, but 50 % asymmetric
  EXPECT_EQ(argument_of([&] { adastab::require_symmetric("Q", p); }), "Q");
  EXPECT_NO_THROW(adastab::require_symmetric("Q", Mat::Zero(3, 3).eval()));
}

TEST(Checks, SemidefiniteAcceptsRoundoffNegatives) {
  Mat q = Mat::Zero(3, 3);
  q(0, 0) = 1e6;
  q(1, 1) = -1e-12;   // relative -1e-18: roundoff
  EXPECT_NO_THROW(adastab::require_positive_semidefinite("Q", q));
  q(1, 1) = -1.0;     // relative -1e-6: indefinite
  EXPECT_EQ(argument_of([&] { adastab::require_positive_semidefinite("Q", q); }), "Q");
}

TEST(Checks, DefiniteRejectsNumericallySingular) {
  Mat r = Mat::Identity(2, 2);
  EXPECT_NO_THROW(adastab::require_positive_definite("R", r));
  r(1, 1) = 1e-20;
  EXPECT_EQ(argument_of([&] { adastab::require_positive_definite("R", r); }), "R");
  r(1, 1) = -1;
  EXPECT_THROW(adastab::require_positive_definite("R", r), adastab::InvalidArgument);
  EXPECT_THROW(adastab::require_positive_definite("R", Mat(0, 0)), adastab::DimensionError);
}

TEST(Checks, PositiveScalar) {
  EXPECT_NO_THROW(adastab::require_positive("h", 0.01));
  EXPECT_EQ(argument_of([] { adastab::require_positive("h", 0.0); }), "h");
  EXPECT_THROW(adastab::require_positive("h", std::numeric_limits<double>::quiet_NaN()), adastab::InvalidArgument);
  EXPECT_THROW(adastab::require_positive("h", std::numeric_limits<double>::infinity()), adastab::InvalidArgument);
}

TEST(Checks, ErrorHierarchy) {
  adastab::NotWellPosedError e("A, B", "is not stabilisable");
  const std::invalid_argument& base = e;
  EXPECT_NE(std::string(base.what()).find("'A, B' is not stabilisable"), std::string::npos);
  adastab::NumericalError n("DARE did not converge", 1e-3, 100);
  EXPECT_DOUBLE_EQ(n.residual(), 1e-3);
  EXPECT_EQ(n.iterations(), 100);
  EXPECT_NE(std::string(n.what()).find("residual"), std::string::npos);
}
}  // namespace
