// adastab/simulate/cvode_integrator.hpp -- RAII wrapper of SUNDIALS CVODE
// (variable-order BDF, Newton iteration, dense direct linear solver) for stiff
// ODEs y' = f(t, y) in double precision.
//
// Why CVODE: the drill-string friction of Eq. (5.1) has a stick band of width
// w_c = 1e-4 rad/s (thesis-notes item 14), which makes the plant stiff; an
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
// @throws adastab::DimensionError, adastab::InvalidArgument  bad arguments.
// @throws adastab::simulate::CvodeError                      CVODE failed.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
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

/// A CVODE failure: a NumericalError carrying CVODE's return flag.
class CvodeError : public NumericalError {
 public:
  CvodeError(const std::string& what, int flag) : NumericalError(what), flag_(flag) {}
  /// CVODE's (negative) return flag, e.g. CV_TOO_MUCH_WORK = -1.
  int flag() const noexcept { return flag_; }

 private:
  int flag_;
};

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
                  Jacobian jacobian = Jacobian())
      : n_(n), f_(std::move(f)), jac_(std::move(jacobian)), options_(options) {
    if (n < 1) throw DimensionError("n", "must be >= 1");
    if (!f_) throw InvalidArgument("f", "must be a callable right-hand side");
    validate(options_, n);
    try {
      create();
    } catch (...) {
      release();
      throw;
    }
  }
  ~CvodeIntegrator() { release(); }
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  Eigen::Index size() const noexcept { return n_; }
  const CvodeOptions& options() const noexcept { return options_; }
  double time() const noexcept { return t_; }

  /// Installs (or, with an empty function, removes) the analytic Jacobian.
  void set_jacobian(Jacobian jacobian) {
    jac_ = std::move(jacobian);
    check(CVodeSetJacFn(mem_, jac_ ? &CvodeIntegrator::jac_trampoline : nullptr), "CVodeSetJacFn");
  }

  /// Restarts the integration at (t0, y0): CVODE forgets its history (order 1,
  /// new initial step), as needed after a discontinuity of f.
  /// @throws DimensionError, InvalidArgument.
  void reinit(double t0, const Eigen::Ref<const Vector>& y0) {
    require_size("y0", y0, n_, 1);
    if (!std::isfinite(t0)) throw InvalidArgument("t0", "must be finite");
    if (!y0.allFinite()) throw InvalidArgument("y0", "must have finite entries (found NaN or Inf)");
    Eigen::Map<Vector>(N_VGetArrayPointer(y_), n_) = y0;
    totals_ = stats();  // CVodeReInit resets CVODE's counters
    check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
    if (options_.initial_step > 0) check(CVodeSetInitStep(mem_, options_.initial_step), "CVodeSetInitStep");
    t_ = t0;
  }

  /// Integrates from time() to exactly t_out and writes y(t_out).
  /// @throws DimensionError, InvalidArgument, CvodeError, or what f threw.
  void integrate_to(double t_out, Eigen::Ref<Vector> y) {
    require_size("y", y, n_, 1);
    if (!(std::isfinite(t_out) && t_out > t_))
      throw InvalidArgument("t_out", "must be finite and after the current time");
    check(CVodeSetStopTime(mem_, t_out), "CVodeSetStopTime");
    message_[0] = '\0';
    double t_reached = t_;
    const int flag = CVode(mem_, t_out, y_, &t_reached, CV_NORMAL);
    if (pending_) {
      std::exception_ptr e = pending_;
      pending_ = nullptr;
      std::rethrow_exception(e);
    }
    if (flag < 0) fail(flag, "CVode", t_reached);
    t_ = t_out;
    y = Eigen::Map<const Vector>(N_VGetArrayPointer(y_), n_);
  }

  /// Counters since construction (summed over restarts).
  CvodeStats stats() const {
    CvodeStats s = totals_;
    long v = 0;
    s.steps += (CVodeGetNumSteps(mem_, &v) == CV_SUCCESS) ? v : 0;
    s.rhs_evaluations += (CVodeGetNumRhsEvals(mem_, &v) == CV_SUCCESS) ? v : 0;
    s.jacobian_evaluations += (CVodeGetNumJacEvals(mem_, &v) == CV_SUCCESS) ? v : 0;
    s.jacobian_rhs_evaluations += (CVodeGetNumLinRhsEvals(mem_, &v) == CV_SUCCESS) ? v : 0;
    s.error_test_failures += (CVodeGetNumErrTestFails(mem_, &v) == CV_SUCCESS) ? v : 0;
    s.nonlinear_convergence_failures += (CVodeGetNumNonlinSolvConvFails(mem_, &v) == CV_SUCCESS) ? v : 0;
    return s;
  }

 private:
  static void validate(const CvodeOptions& o, Eigen::Index n) {
    if (!(std::isfinite(o.relative_tolerance) && o.relative_tolerance >= 0))
      throw InvalidArgument("options.relative_tolerance", "must be finite and >= 0");
    if (o.absolute_tolerances.size() != 0) {
      require_size("options.absolute_tolerances", o.absolute_tolerances, n, 1);
      if (!o.absolute_tolerances.allFinite() || (o.absolute_tolerances.array() < 0).any())
        throw InvalidArgument("options.absolute_tolerances", "must have finite entries >= 0");
      if (o.relative_tolerance == 0 && (o.absolute_tolerances.array() == 0).any())
        throw InvalidArgument("options.absolute_tolerances",
                              "must be > 0 where relative_tolerance is 0");
    } else {
      if (!(std::isfinite(o.absolute_tolerance) && o.absolute_tolerance >= 0))
        throw InvalidArgument("options.absolute_tolerance", "must be finite and >= 0");
      if (o.relative_tolerance == 0 && o.absolute_tolerance == 0)
        throw InvalidArgument("options.absolute_tolerance",
                              "and relative_tolerance must not both be 0");
    }
    if (o.max_steps < 1) throw InvalidArgument("options.max_steps", "must be >= 1");
    if (!(std::isfinite(o.max_step) && o.max_step >= 0))
      throw InvalidArgument("options.max_step", "must be finite and >= 0 (0: unlimited)");
    if (!(std::isfinite(o.initial_step) && o.initial_step >= 0))
      throw InvalidArgument("options.initial_step", "must be finite and >= 0 (0: CVODE's estimate)");
    if (o.max_order < 1 || o.max_order > 5) throw InvalidArgument("options.max_order", "must be in 1..5");
  }

  void create() {
    if (SUNContext_Create(nullptr, &ctx_) != 0 || ctx_ == nullptr)
      throw CvodeError("SUNContext_Create failed", -100);
    y_ = N_VNew_Serial(static_cast<sunindextype>(n_), ctx_);
    if (y_ == nullptr) throw CvodeError("N_VNew_Serial failed", -100);
    Eigen::Map<Vector>(N_VGetArrayPointer(y_), n_).setZero();
    mem_ = CVodeCreate(CV_BDF, ctx_);
    if (mem_ == nullptr) throw CvodeError("CVodeCreate failed", -100);
    check(CVodeSetErrHandlerFn(mem_, &CvodeIntegrator::error_handler, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_, &CvodeIntegrator::rhs_trampoline, 0.0, y_), "CVodeInit");
    check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
    if (options_.absolute_tolerances.size() != 0) {
      abstol_ = N_VNew_Serial(static_cast<sunindextype>(n_), ctx_);
      if (abstol_ == nullptr) throw CvodeError("N_VNew_Serial failed", -100);
      Eigen::Map<Vector>(N_VGetArrayPointer(abstol_), n_) = options_.absolute_tolerances;
      check(CVodeSVtolerances(mem_, options_.relative_tolerance, abstol_), "CVodeSVtolerances");
    } else {
      check(CVodeSStolerances(mem_, options_.relative_tolerance, options_.absolute_tolerance),
            "CVodeSStolerances");
    }
    A_ = SUNDenseMatrix(static_cast<sunindextype>(n_), static_cast<sunindextype>(n_), ctx_);
    if (A_ == nullptr) throw CvodeError("SUNDenseMatrix failed", -100);
    LS_ = SUNLinSol_Dense(y_, A_, ctx_);
    if (LS_ == nullptr) throw CvodeError("SUNLinSol_Dense failed", -100);
    check(CVodeSetLinearSolver(mem_, LS_, A_), "CVodeSetLinearSolver");
    if (jac_) check(CVodeSetJacFn(mem_, &CvodeIntegrator::jac_trampoline), "CVodeSetJacFn");
    check(CVodeSetMaxNumSteps(mem_, options_.max_steps), "CVodeSetMaxNumSteps");
    if (options_.max_step > 0) check(CVodeSetMaxStep(mem_, options_.max_step), "CVodeSetMaxStep");
    check(CVodeSetMaxOrd(mem_, options_.max_order), "CVodeSetMaxOrd");
  }

  void release() noexcept {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (LS_ != nullptr) SUNLinSolFree(LS_);
    if (A_ != nullptr) SUNMatDestroy(A_);
    if (abstol_ != nullptr) N_VDestroy(abstol_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (ctx_ != nullptr) SUNContext_Free(&ctx_);
    mem_ = nullptr, LS_ = nullptr, A_ = nullptr, abstol_ = nullptr, y_ = nullptr, ctx_ = nullptr;
  }

  void check(int flag, const char* call) {
    if (flag < 0) fail(flag, call, t_);
  }

  [[noreturn]] void fail(int flag, const char* call, double t_reached) {
    char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
    std::string what = std::string("CVODE ") + call + " failed with " +
                       (name != nullptr ? name : "unknown flag") + " (" + std::to_string(flag) +
                       ") at t = " + std::to_string(t_reached);
    std::free(name);
    if (message_[0] != '\0') what += ": " + std::string(message_);
    throw CvodeError(what, flag);
  }

  static int rhs_trampoline(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<CvodeIntegrator*>(user);
    try {
      const Eigen::Map<const Vector> ym(N_VGetArrayPointer(y), self->n_);
      Eigen::Map<Vector> dm(N_VGetArrayPointer(ydot), self->n_);
      self->f_(t, ym, dm);
      return dm.allFinite() ? 0 : 1;  // > 0: recoverable, CVODE retries a smaller step
    } catch (...) {
      self->pending_ = std::current_exception();
      return -1;
    }
  }

  static int jac_trampoline(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector,
                            N_Vector, N_Vector) {
    auto* self = static_cast<CvodeIntegrator*>(user);
    try {
      const Eigen::Map<const Vector> ym(N_VGetArrayPointer(y), self->n_);
      // SUNDenseMatrix stores columns contiguously (column-major, ld = rows).
      Eigen::Map<Eigen::MatrixXd> Jm(SUNDenseMatrix_Data(J), self->n_, self->n_);
      self->jac_(t, ym, Jm);
      return Jm.allFinite() ? 0 : 1;
    } catch (...) {
      self->pending_ = std::current_exception();
      return -1;
    }
  }

  static void error_handler(int error_code, const char* module, const char* function, char* msg,
                            void* user) {
    auto* self = static_cast<CvodeIntegrator*>(user);
    if (error_code == CV_WARNING) return;  // warnings do not change the result
    std::snprintf(self->message_, sizeof(self->message_), "[%s %s] %s", module ? module : "",
                  function ? function : "", msg ? msg : "");
  }

  Eigen::Index n_;
  Rhs f_;
  Jacobian jac_;
  CvodeOptions options_;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector abstol_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  void* mem_ = nullptr;
  double t_ = 0.0;
  CvodeStats totals_;
  std::exception_ptr pending_;
  char message_[512] = {0};
};

}  // namespace simulate
}  // namespace adastab
