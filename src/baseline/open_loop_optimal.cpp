// The double instantiations of baseline/open_loop_optimal.hpp (declared
// extern there) and its NLopt driver. Component adastab::optimize: the only
// translation unit that sees <nlopt.hpp>.
#include "adastab/baseline/open_loop_optimal.hpp"

#include <nlopt.hpp>

#include <cmath>
#include <exception>
#include <new>
#include <vector>

namespace adastab {
namespace baseline {
namespace detail {
namespace olo {

static_assert(kNloptFailure == static_cast<int>(nlopt::FAILURE), "nlopt_result code of FAILURE");
static_assert(kNloptForcedStop == static_cast<int>(nlopt::FORCED_STOP), "nlopt_result code of FORCED_STOP");

namespace {

nlopt::algorithm to_nlopt(OpenLoopAlgorithm a) {
  switch (a) {
    case OpenLoopAlgorithm::Lbfgs: return nlopt::LD_LBFGS;
    case OpenLoopAlgorithm::Mma: return nlopt::LD_MMA;
    case OpenLoopAlgorithm::Ccsaq: return nlopt::LD_CCSAQ;
    case OpenLoopAlgorithm::Slsqp: return nlopt::LD_SLSQP;
  }
  throw InvalidArgument("options.algorithm", "is not one of the OpenLoopAlgorithm values");
}

struct ObjectiveThunk {
  Objective objective;
  void* data;
};

double thunk_objective(const std::vector<double>& x, std::vector<double>& g, void* raw) {
  const auto* t = static_cast<const ObjectiveThunk*>(raw);
  bool stop = false;
  const double J = t->objective(x, g, t->data, stop);
  if (stop) throw nlopt::forced_stop();
  return J;
}

}  // namespace

bool converged(int nlopt_code) {
  const auto r = static_cast<nlopt::result>(nlopt_code);
  return r == nlopt::SUCCESS || r == nlopt::STOPVAL_REACHED || r == nlopt::FTOL_REACHED ||
         r == nlopt::XTOL_REACHED;
}

const char* result_name(int nlopt_code) {
  return nlopt_result_to_string(static_cast<nlopt_result>(nlopt_code));
}

void check_options(const OpenLoopOptions& o) {
  to_nlopt(o.algorithm);
  auto nonneg = [](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0)) throw InvalidArgument(name, "must be finite and >= 0");
  };
  nonneg("options.xtol_rel", o.xtol_rel);
  nonneg("options.xtol_abs", o.xtol_abs);
  nonneg("options.ftol_rel", o.ftol_rel);
  nonneg("options.max_seconds", o.max_seconds);
  if (o.max_evaluations < 1) throw InvalidArgument("options.max_evaluations", "must be >= 1");
  if (o.multistart < 0) throw InvalidArgument("options.multistart", "must be >= 0");
  if (o.lbfgs_memory < 0) throw InvalidArgument("options.lbfgs_memory", "must be >= 0");
}

int nlopt_run(const OpenLoopOptions& options, const std::vector<double>& lb, const std::vector<double>& ub,
              std::vector<double>& x, Objective objective, void* data) {
  ObjectiveThunk thunk{objective, data};
  nlopt::opt o(to_nlopt(options.algorithm), static_cast<unsigned>(x.size()));
  o.set_lower_bounds(lb);
  o.set_upper_bounds(ub);
  o.set_min_objective(&thunk_objective, &thunk);
  o.set_xtol_rel(options.xtol_rel);
  if (options.xtol_abs > 0) o.set_xtol_abs(options.xtol_abs);
  o.set_ftol_rel(options.ftol_rel);
  o.set_maxeval(options.max_evaluations);
  if (options.max_seconds > 0) o.set_maxtime(options.max_seconds);
  if (options.algorithm == OpenLoopAlgorithm::Lbfgs && options.lbfgs_memory > 0)
    o.set_vector_storage(static_cast<unsigned>(options.lbfgs_memory));
  double f = 0;
  nlopt::result r;
  try {
    r = o.optimize(x, f);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception&) {
    // NLopt sets the status before throwing (roundoff-limited, forced stop, failure).
    r = o.last_optimize_result();
  }
  return static_cast<int>(r);
}

}  // namespace olo
}  // namespace detail

template class OpenLoopCost<double>;
template OpenLoopResult<double> solve_open_loop_optimal<double>(OpenLoopCost<double>&, const OpenLoopOptions&,
                                                                const Eigen::MatrixXd&);
template OpenLoopResult<double> solve_open_loop_optimal<double>(const OpenLoopProblem<double>&, const OpenLoopOptions&,
                                                                const Eigen::MatrixXd&);
template class OpenLoopOptimal<double>;

}  // namespace baseline
}  // namespace adastab
