// adastab/simulate/cvode_integrator.hpp -- RAII wrapper of SUNDIALS CVODE
// (variable-order BDF, Newton iteration, dense direct linear solver) for stiff
// ODEs y' = f(t, y) in double precision.
//
// Why CVODE: the drill-string friction of Eq. (5.1) has a stick band of width
// w_c = 1e-4 rad/s (docs/interpretations.md#stiff-friction), which makes the plant stiff; an
// explicit method would need steps of the order of the stick band's time
// constant. CVODE (Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
// differential/algebraic equation solvers", ACM TOMS 31(3), 2005) is a well
// kept, stiff-capable integrator with local error control, shipped by Debian
// (libsundials-dev 6.4).
//
// Usage: construct once (allocates CVODE's memory, the dense matrix and the
// linear solver), then per interval reinit(t0, y0) and integrate_to(t1, y).
// integrate_to stops exactly at t1 (CVodeSetStopTime), so a sampled-data loop
// that restarts at every sample (the held input jumps there) never integrates
// across a discontinuity. After construction neither call allocates (CVODE's
// workspace is preallocated; the callbacks are std::function invocations).
//
// Error handling
// --------------
//  * a negative CVODE return flag throws CvodeError (a NumericalError) whose
//    message holds the flag's name (e.g. CV_TOO_MUCH_WORK, CV_CONV_FAILURE),
//    the time reached and CVODE's own message; flag() returns the flag;
//  * a right-hand side that returns a non-finite derivative is reported to
//    CVODE as a recoverable failure (it retries with a smaller step) and
//    ends as CvodeError(CV_REPTD_RHSFUNC_ERR / CV_RHSFUNC_FAIL ...) if it
//    persists;
//  * an exception thrown by the right-hand side or the Jacobian is caught at
//    the C boundary (it must not unwind through CVODE) and rethrown unchanged
//    from integrate_to().
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  n >= 1; f non-empty; relative_tolerance finite >= 0, absolute_tolerance
//  finite >= 0 (or absolute_tolerances of size n, entries finite >= 0), not
//  both zero; max_steps >= 1; max_step, initial_step finite >= 0 (0: no
//  limit / CVODE's estimate); 1 <= max_order <= 5; y0 of size n, finite;
//  t_out finite and past the current time.
//
// SUNDIALS is private to the library (component adastab::simulation): the
// CVODE memory, the vectors, the dense matrix and the linear solver live
// behind a pImpl in src/simulate/cvode_integrator.cpp, so this header
// includes no SUNDIALS header. Double precision only (CVODE's realtype and
// N_Vector are double).
//
// @throws adastab::DimensionError, adastab::InvalidArgument  bad arguments.
// @throws adastab::simulate::CvodeError                      CVODE failed.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace simulate {

/// Options of CvodeIntegrator (and NonlinearPlant).
struct CvodeOptions {
  double relative_tolerance = 1e-8;   ///< CVODE reltol
  double absolute_tolerance = 1e-10;  ///< CVODE abstol (all components)
  /// Per-component abstol (size n of the integrated system; empty: the scalar).
  Eigen::VectorXd absolute_tolerances;
  long max_steps = 500000;   ///< internal steps per integrate_to() (CVodeSetMaxNumSteps)
  double max_step = 0.0;     ///< largest internal step [s]; 0 = unlimited
  double initial_step = 0.0; ///< first step after reinit [s]; 0 = CVODE's estimate
  int max_order = 5;         ///< BDF order cap (1..5)
};

/// (Declared in adastab/core/error.hpp with the other exception types.)
using adastab::CvodeError;

/// Counters of the integrator since construction.
struct CvodeStats {
  long steps = 0;
  long rhs_evaluations = 0;           ///< f calls of the integration itself
  long jacobian_evaluations = 0;
  long jacobian_rhs_evaluations = 0;  ///< f calls of the difference-quotient Jacobian
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
};

class CvodeIntegrator {
 public:
  using Vector = Eigen::VectorXd;
  using Rhs = std::function<void(double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Vector> ydot)>;
  /// Dense Jacobian J = df/dy (n x n); optional (default: CVODE's difference quotients).
  using Jacobian =
      std::function<void(double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Eigen::MatrixXd> J)>;

  /// @throws DimensionError, InvalidArgument, CvodeError (allocation in CVODE failed).
  CvodeIntegrator(Eigen::Index n, Rhs f, const CvodeOptions& options = CvodeOptions(),
                  Jacobian jacobian = Jacobian());
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  /// A moved-from integrator may only be destroyed or assigned to.
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;

  Eigen::Index size() const noexcept { return n_; }
  const CvodeOptions& options() const noexcept { return options_; }
  double time() const noexcept { return t_; }

  /// Installs (or, with an empty function, removes) the analytic Jacobian.
  void set_jacobian(Jacobian jacobian);

  /// Restarts the integration at (t0, y0): CVODE forgets its history (order 1,
  /// new initial step), as needed after a discontinuity of f.
  /// @throws DimensionError, InvalidArgument.
  void reinit(double t0, const Eigen::Ref<const Vector>& y0);

  /// Integrates from time() to exactly t_out and writes y(t_out).
  /// @throws DimensionError, InvalidArgument, CvodeError, or what f threw.
  void integrate_to(double t_out, Eigen::Ref<Vector> y);

  /// Counters since construction (summed over restarts).
  CvodeStats stats() const;

 private:
  struct Impl;  // the SUNDIALS objects and the C callbacks (src/simulate/cvode_integrator.cpp)
  static void validate(const CvodeOptions& o, Eigen::Index n);

  Eigen::Index n_;
  CvodeOptions options_;
  double t_ = 0.0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace simulate
}  // namespace adastab
