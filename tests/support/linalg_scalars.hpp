// tests/support/linalg_scalars.hpp -- the linalg solvers for long double and
// float, compiled once for all of tests/linalg.
//
// The library compiles the solvers for double only (src/linalg). The linalg
// tests also run them in long double (references) and float (smoke tests),
// and each test file used to instantiate the whole solver stack again for
// both: test_care.cpp alone took 269 s to compile, most of it those
// instantiations. Including this header declares them `extern template`, so a
// test file only calls them; tests/support/linalg_scalars.cpp defines them
// once for the test executables that link adastab_test_linalg_scalars.
#pragma once

#include "adastab/linalg/balance.hpp"
#include "adastab/linalg/checks.hpp"
#include "adastab/linalg/hamiltonian.hpp"
#include "adastab/linalg/hinf_norm.hpp"
#include "adastab/linalg/lyapunov.hpp"
#include "adastab/linalg/riccati.hpp"
#include "adastab/linalg/schur.hpp"
#include "adastab/linalg/stein.hpp"
#include "adastab/linalg/sylvester.hpp"

// ADASTAB_TEST_LINALG_SCALAR(prefix, S): every solver the tests call for S,
// preceded by `prefix` (`extern template` here, `template` in the .cpp).
#define ADASTAB_TEST_LINALG_SCALAR(prefix, S)                                                                  \
  namespace adastab {                                                                                           \
  namespace linalg {                                                                                            \
  prefix class RealSchurFactor<S>;                                                                              \
  prefix Eigen::Matrix<S, -1, 1> balance_state<S>(const Eigen::Matrix<S, -1, -1>&, const Eigen::Matrix<S, -1, -1>&, \
                                                  const Eigen::Matrix<S, -1, -1>&);                             \
  prefix HamiltonianSchurResult<S> care_hamiltonian_schur<S>(const Eigen::Matrix<S, -1, -1>&,                   \
                                                             const Eigen::Matrix<S, -1, -1>&,                   \
                                                             const Eigen::Matrix<S, -1, -1>&);                  \
  namespace riccati_detail {                                                                                    \
  prefix RiccatiResult<S> solve_dare<S>(const MatrixRef<S>&, const MatrixRef<S>&, const MatrixRef<S>&,         \
                                        const MatrixRef<S>&, const RiccatiOptions<S>&);                         \
  prefix RiccatiResult<S> solve_care<S>(const MatrixRef<S>&, const MatrixRef<S>&, const MatrixRef<S>&,         \
                                        const MatrixRef<S>&, const RiccatiOptions<S>&);                         \
  prefix DreResult<S> solve_dre<S>(const MatrixRef<S>&, const MatrixRef<S>&, const MatrixRef<S>&,              \
                                   const MatrixRef<S>&, int, const MatrixRef<S>&, const DreOptions<S>&);        \
  }                                                                                                             \
  namespace detail {                                                                                            \
  prefix bool pbh_full_rank<S>(const RealMatrixRef<S>&, const RealMatrixRef<S>&, bool, TimeDomain, S);         \
  prefix S spectral_radius<S>(const RealMatrixRef<S>&);                                                         \
  prefix S gelfand_bound<S>(const RealMatrixRef<S>&, int, GelfandNorm);                                         \
  prefix HinfNormResult<S> hinf_norm<S>(const HMatrixRef<S>&, const HMatrixRef<S>&, const HMatrixRef<S>&,        \
                                        const HMatrixRef<S>&, const HinfNormOptions<S>&);                       \
  prefix HinfNormResult<S> hinf_norm_discrete<S>(const HMatrixRef<S>&, const HMatrixRef<S>&,                     \
                                                 const HMatrixRef<S>&, const HMatrixRef<S>&,                    \
                                                 const HinfNormOptions<S>&);                                    \
  prefix DenseMatrix<S> solve_lyapunov<S>(const RealSchurFactor<S>&, const MatrixRef<S>&);                      \
  prefix DenseMatrix<S> solve_lyapunov<S>(const MatrixRef<S>&, const MatrixRef<S>&);                            \
  prefix DenseMatrix<S> solve_stein<S>(const RealSchurFactor<S>&, const MatrixRef<S>&);                         \
  prefix DenseMatrix<S> solve_stein<S>(const MatrixRef<S>&, const MatrixRef<S>&);                               \
  prefix DenseMatrix<S> solve_sylvester<S>(const RealSchurFactor<S>&, const RealSchurFactor<S>&,                \
                                           const MatrixRef<S>&);                                                \
  prefix DenseMatrix<S> solve_sylvester<S>(const RealSchurFactor<S>&, const MatrixRef<S>&, const MatrixRef<S>&);\
  prefix DenseMatrix<S> solve_sylvester<S>(const MatrixRef<S>&, const RealSchurFactor<S>&, const MatrixRef<S>&);\
  prefix DenseMatrix<S> solve_sylvester<S>(const MatrixRef<S>&, const MatrixRef<S>&, const MatrixRef<S>&);      \
  prefix DenseMatrix<S> solve_stein_sylvester<S>(const RealSchurFactor<S>&, const RealSchurFactor<S>&,          \
                                                 const MatrixRef<S>&);                                          \
  prefix DenseMatrix<S> solve_stein_sylvester<S>(const RealSchurFactor<S>&, const MatrixRef<S>&,                \
                                                 const MatrixRef<S>&);                                          \
  prefix DenseMatrix<S> solve_stein_sylvester<S>(const MatrixRef<S>&, const RealSchurFactor<S>&,                \
                                                 const MatrixRef<S>&);                                          \
  prefix DenseMatrix<S> solve_stein_sylvester<S>(const MatrixRef<S>&, const MatrixRef<S>&, const MatrixRef<S>&);\
  }                                                                                                             \
  }                                                                                                             \
  }

ADASTAB_TEST_LINALG_SCALAR(extern template, long double)
ADASTAB_TEST_LINALG_SCALAR(extern template, float)
