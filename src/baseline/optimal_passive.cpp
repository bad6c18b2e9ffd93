// The double instantiations of baseline/optimal_passive.hpp (declared extern
// there) and its third-party code: the UMFPACK factorisation of the
// Kronecker system and the NLopt driver. Component adastab::optimize: the
// only translation unit that sees <nlopt.hpp> and <Eigen/UmfPackSupport>.
#include "adastab/baseline/optimal_passive.hpp"

#include <Eigen/UmfPackSupport>
#include <nlopt.hpp>

#include <exception>
#include <string>
#include <vector>

namespace adastab {
namespace baseline {
namespace detail {

template <>
Eigen::VectorXd kronecker_lu_solve<double>(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& X,
                                           const Eigen::VectorXd& rhs) {
  Eigen::UmfPackLU<Eigen::SparseMatrix<double, Eigen::ColMajor, int>> lu;
  lu.compute(X);
  if (lu.info() != Eigen::Success)
    throw NotWellPosedError("A", "gives a numerically singular Kronecker sum I (x) A' + A' (x) I "
                                 "(UMFPACK factorisation failed: lambda_i + lambda_j ~ 0)");
  Eigen::VectorXd v = lu.solve(rhs);
  if (lu.info() != Eigen::Success) throw NumericalError("UMFPACK solve of the Kronecker system failed");
  return v;
}

namespace {

struct BoxObjectiveThunk {
  NloptBoxObjective objective;
  void* data;
};

double box_objective(const std::vector<double>& x, std::vector<double>& /*grad: derivative-free*/, void* raw) {
  const auto* t = static_cast<const BoxObjectiveThunk*>(raw);
  return t->objective(x, t->data);
}

}  // namespace

NloptBoxOutcome nlopt_minimise_box(PassiveSearchMethod method, std::vector<double>& x, NloptBoxObjective objective,
                                   void* data, int max_evaluations, double xtol_abs, double ftol_rel,
                                   double initial_step) {
  nlopt::algorithm alg = nlopt::LN_BOBYQA;
  if (method == PassiveSearchMethod::NloptSbplx) alg = nlopt::LN_SBPLX;
  if (method == PassiveSearchMethod::NloptCobyla) alg = nlopt::LN_COBYLA;
  const unsigned dim = static_cast<unsigned>(x.size());
  BoxObjectiveThunk thunk{objective, data};
  nlopt::opt opt(alg, dim);
  opt.set_lower_bounds(std::vector<double>(dim, -1.0));
  opt.set_upper_bounds(std::vector<double>(dim, 1.0));
  opt.set_min_objective(&box_objective, &thunk);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_abs(std::vector<double>(dim, xtol_abs));
  opt.set_ftol_rel(ftol_rel);
  opt.set_initial_step(std::vector<double>(dim, initial_step));
  NloptBoxOutcome r;
  double fval = 0;
  try {
    const nlopt::result res = opt.optimize(x, fval);
    r.nlopt_code = static_cast<int>(res);
    if (res == nlopt::MAXEVAL_REACHED || res == nlopt::MAXTIME_REACHED) {
      r.status = OptimisationStatus::MaxEvaluationsReached;
      r.message = "NLopt: evaluation cap reached";
    } else {
      r.status = OptimisationStatus::Converged;
      r.message = res == nlopt::XTOL_REACHED   ? "NLopt: xtol_abs reached"
                  : res == nlopt::FTOL_REACHED ? "NLopt: ftol_rel reached"
                                               : "NLopt: success";
    }
  } catch (const nlopt::roundoff_limited& e) {
    r.status = OptimisationStatus::RoundoffLimited;
    r.nlopt_code = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
    r.message = std::string("NLopt: roundoff limited: ") + e.what();
  } catch (const std::exception& e) {
    r.status = OptimisationStatus::Failed;
    r.nlopt_code = static_cast<int>(nlopt::FAILURE);
    r.message = std::string("NLopt: ") + e.what();
  }
  return r;
}

}  // namespace detail

template Eigen::MatrixXd solve_lyapunov_kronecker<double>(const Eigen::MatrixXd&, const Eigen::MatrixXd&);
template class PassiveCost<double>;
template OptimalPassiveResult<double> optimal_passive<double>(const Eigen::MatrixXd&, const std::vector<Eigen::MatrixXd>&,
                                                              const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                                              const Eigen::VectorXd&, const Eigen::MatrixXd&,
                                                              const OptimalPassiveOptions<double>&);

}  // namespace baseline
}  // namespace adastab
