// The Benner-Laub-Mehrmann benchmark collections CAREX (continuous) and DAREX
// (discrete) against high-precision references.
// Oracle: tests/linalg/data/riccati_benchmarks.txt, written by
// tests/linalg/data/riccati_benchmarks.py: the problems' double data and
// their stabilising solutions computed in 60-digit arithmetic (mpmath) by
// methods unrelated to adastab's (matrix sign function for the CARE, doubling
// in mpmath for the DARE), each verified there by its residual and the
// stability of its closed loop. The forward error is
// ||P - X_ref||_F / ||X_ref||_F.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"
#include "adastab/linalg/riccati.hpp"

namespace {

using Mat = Eigen::MatrixXd;
using adastab::linalg::RiccatiOptions;

struct Problem {
  std::string name, kind, params;
  Eigen::Index n = 0, m = 0;
  std::map<std::string, Mat> mats;
};

const std::string kData = std::string(ADASTAB_SOURCE_DIR) + "/tests/linalg/data/riccati_benchmarks.txt";

std::vector<Problem> load_all() {
  std::vector<Problem> out;
  std::ifstream in(kData);
  std::string word;
  while (in >> word) {
    if (word[0] == '#') {
      std::getline(in, word);
      continue;
    }
    if (word != "problem") throw std::runtime_error("riccati_benchmarks.txt: unexpected '" + word + "'");
    Problem p;
    in >> p.name >> p.kind >> p.n >> p.m >> p.params;
    while (in >> word && word != "end") {
      std::string key;
      Eigen::Index r = 0, c = 0;
      in >> key >> r >> c;
      Mat M(r, c);
      for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index j = 0; j < c; ++j) in >> M(i, j);
      p.mats[key] = M;
    }
    out.push_back(std::move(p));
  }
  return out;
}

const std::vector<Problem>& problems() {
  static const std::vector<Problem> all = load_all();
  return all;
}

std::vector<std::string> names_of(const std::string& kind) {
  std::vector<std::string> v;
  for (const auto& p : problems())
    if (p.kind == kind) v.push_back(p.name);
  return v;
}

const Problem& find(const std::string& name) {
  for (const auto& p : problems())
    if (p.name == name) return p;
  throw std::runtime_error("no problem " + name);
}

/// Forward-error bound each problem must meet: 1e-10 unless its conditioning
/// says otherwise (the figures are in docs/numerics.md).
///  * carex17 (n = 21): 2e-7, SLICOT's Schur method's forward error on it.
///  * darex14 (tau = 1e8): 1e-8; rounding its data to double alone moves the
///    solution by 2.3e-9 (the generator's closed-form check).
///  * carex10 (eps = 1e-7): the doubling alone returns 7.9e-10 with residual
///    1.2e-16 where the Schur method alone reaches 2.4e-16; the conditioning
///    check (estimate 6.4e-9) makes Automatic run both and keep the Schur
///    result, so the general 1e-10 applies.
double bound_of(const std::string& name) {
  static const std::map<std::string, double> b = {{"carex17", 2e-7}, {"darex14", 1e-8}};
  const auto it = b.find(name);
  return it == b.end() ? 1e-10 : it->second;
}

/// CAREX 14 (eps = 1e-6): a closed-loop pole at -5e-13 (condition ~1e12).
/// The best double result we can compute (the Schur method's) has a forward
/// error of 3.5e-4 at a residual of 2.5e-16; no double-precision method
/// reaches 1e-6, so solve_care must throw rather than return it.
bool too_ill_conditioned(const std::string& name) { return name == "carex14"; }

/// CAREX 3 and 4 as carex.m defines them have an indefinite Q (smallest
/// eigenvalues -5.1e-4 resp. -0.137), outside solve_care's precondition
/// Q >= 0; they stay in the data so that the rejection is tested.
bool outside_preconditions(const std::string& name) { return name == "carex3" || name == "carex4"; }

struct Outcome {
  bool solved = false;
  std::string error, invalid_argument;
  double forward = 0, residual = 0, estimate = 0;
  int iterations = 0, refinement = 0;
  adastab::linalg::RiccatiMethod method = adastab::linalg::RiccatiMethod::Automatic;
};

const char* method_name(adastab::linalg::RiccatiMethod m) {
  switch (m) {
    case adastab::linalg::RiccatiMethod::Doubling:
      return "doubling";
    case adastab::linalg::RiccatiMethod::HamiltonianSchur:
      return "hamiltonian-schur";
    default:
      return "automatic";
  }
}

Outcome run(const Problem& p,
            adastab::linalg::RiccatiMethod method = adastab::linalg::RiccatiMethod::Automatic,
            double max_forward_error = adastab::linalg::default_max_forward_error<double>()) {
  Outcome o;
  const Mat& A = p.mats.at("A");
  const Mat& B = p.mats.at("B");
  const Mat& Q = p.mats.at("Q");
  const Mat& R = p.mats.at("R");
  const Mat& X = p.mats.at("X");
  RiccatiOptions<double> opt;
  opt.method = method;
  opt.max_forward_error = max_forward_error;
  if (p.mats.count("S")) opt.N = p.mats.at("S");
  try {
    const auto r = p.kind == "care" ? adastab::linalg::solve_care(A, B, Q, R, opt)
                                    : adastab::linalg::solve_dare(A, B, Q, R, opt);
    o.solved = true;
    o.forward = (r.P - X).norm() / X.norm();
    o.residual = r.relative_residual;
    o.estimate = r.forward_error_estimate;
    o.iterations = r.iterations;
    o.refinement = r.refinement_steps;
    o.method = r.method;
  } catch (const adastab::InvalidArgument& e) {
    o.error = e.what();
    o.invalid_argument = e.argument();
  } catch (const std::exception& e) {
    o.error = e.what();
  }
  return o;
}

class RiccatiBenchmark : public ::testing::TestWithParam<std::string> {};

TEST_P(RiccatiBenchmark, ForwardErrorAgainstHighPrecisionReference) {
  const Problem& p = find(GetParam());
  const Outcome o = run(p);
  if (o.solved)
    std::printf("[bench] %s (%s) n=%ld m=%ld forward %.1e residual %.1e estimate %.1e path %s doubling %d newton %d\n",
                p.name.c_str(), p.params.c_str(), static_cast<long>(p.n), static_cast<long>(p.m), o.forward,
                o.residual, o.estimate, method_name(o.method), o.iterations, o.refinement);
  else
    std::printf("[bench] %s (%s) n=%ld m=%ld threw: %s\n", p.name.c_str(), p.params.c_str(),
                static_cast<long>(p.n), static_cast<long>(p.m), o.error.c_str());
  if (outside_preconditions(p.name)) {
    // Q as the collection gives it is indefinite: solve_care's documented
    // precondition check must reject it, naming Q.
    EXPECT_FALSE(o.solved);
    EXPECT_EQ(o.invalid_argument, "Q") << o.error;
    return;
  }
  if (too_ill_conditioned(p.name)) {
    EXPECT_FALSE(o.solved);
    EXPECT_NE(o.error.find("ill-conditioned"), std::string::npos) << o.error;
    // Without the check the result comes back, and its estimate says what
    // the reference confirms: far from 1e-6.
    const Outcome u = run(p, adastab::linalg::RiccatiMethod::Automatic, std::numeric_limits<double>::infinity());
    ASSERT_TRUE(u.solved) << u.error;
    EXPECT_GT(u.estimate, 1e-6);
    EXPECT_GT(u.forward, 1e-6);
    return;
  }
  ASSERT_TRUE(o.solved) << o.error;
  EXPECT_LE(o.forward, bound_of(p.name));
  EXPECT_TRUE(o.estimate >= 0 && o.estimate <= 1e-6) << o.estimate;
  if (p.kind != "care") return;
  // The second oracle for the accuracy claim: each CARE method alone. The
  // automatic choice must be within 10x of the better of the two (or at
  // roundoff level, where the ratio means nothing).
  const Outcome d = run(p, adastab::linalg::RiccatiMethod::Doubling);
  const Outcome h = run(p, adastab::linalg::RiccatiMethod::HamiltonianSchur);
  std::printf("[bench] %s alone: doubling %s %.1e (residual %.1e), hamiltonian-schur %s %.1e (residual %.1e)\n",
              p.name.c_str(), d.solved ? "forward" : "threw", d.solved ? d.forward : 0.0, d.residual,
              h.solved ? "forward" : "threw", h.solved ? h.forward : 0.0, h.residual);
  double best = 1.0;
  if (d.solved) best = std::min(best, d.forward);
  if (h.solved) best = std::min(best, h.forward);
  EXPECT_LE(o.forward, std::max(10.0 * best, 1e-14));
}

// The two problems of issue 13, item 8, by name: the doubling alone fails on
// them, the automatic path falls back and says why.
TEST(RiccatiBenchmarkFallback, Carex12And17UseTheHamiltonianSchurMethod) {
  for (const char* name : {"carex12", "carex17"}) {
    const Problem& p = find(name);
    RiccatiOptions<double> opt;
    const auto r = adastab::linalg::solve_care(p.mats.at("A"), p.mats.at("B"), p.mats.at("Q"), p.mats.at("R"), opt);
    EXPECT_EQ(r.method, adastab::linalg::RiccatiMethod::HamiltonianSchur) << name;
    EXPECT_FALSE(r.fallback_reason.empty()) << name;
    opt.method = adastab::linalg::RiccatiMethod::Doubling;
    EXPECT_THROW(adastab::linalg::solve_care(p.mats.at("A"), p.mats.at("B"), p.mats.at("Q"), p.mats.at("R"), opt),
                 adastab::NumericalError)
        << name;
  }
}

// CAREX 10: the conditioning check, not the residual, is what makes the
// automatic path return the Schur method's result.
TEST(RiccatiBenchmarkConditioning, Carex10ReturnsTheSchurResultAndSaysWhy) {
  const Problem& p = find("carex10");
  const auto r = adastab::linalg::solve_care(p.mats.at("A"), p.mats.at("B"), p.mats.at("Q"), p.mats.at("R"));
  EXPECT_EQ(r.method, adastab::linalg::RiccatiMethod::HamiltonianSchur);
  EXPECT_NE(r.fallback_reason.find("estimated forward error"), std::string::npos) << r.fallback_reason;
  EXPECT_GT(r.forward_error_estimate, 1e-10);
  EXPECT_LE((r.P - p.mats.at("X")).norm() / p.mats.at("X").norm(), 1e-14);
}

TEST(RiccatiBenchmarkConditioning, MaxForwardErrorMustBePositive) {
  const Problem& p = find("carex1");
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    RiccatiOptions<double> opt;
    opt.max_forward_error = bad;
    try {
      adastab::linalg::solve_care(p.mats.at("A"), p.mats.at("B"), p.mats.at("Q"), p.mats.at("R"), opt);
      ADD_FAILURE() << "no throw for " << bad;
    } catch (const adastab::InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "options.max_forward_error");
    }
    EXPECT_THROW(adastab::linalg::solve_dare(p.mats.at("A"), p.mats.at("B"), p.mats.at("Q"), p.mats.at("R"), opt),
                 adastab::InvalidArgument);
  }
}

INSTANTIATE_TEST_SUITE_P(Carex, RiccatiBenchmark, ::testing::ValuesIn(names_of("care")),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
INSTANTIATE_TEST_SUITE_P(Darex, RiccatiBenchmark, ::testing::ValuesIn(names_of("dare")),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
