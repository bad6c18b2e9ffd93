// Private to src/registry/ (not installed): the checks and conversions the
// built-in factories share. Definitions in registry.cpp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <typeinfo>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/error.hpp"
#include "adastab/registry/factories.hpp"
#include "adastab/registry/registry.hpp"

namespace adastab {
namespace registry {
namespace detail {

using Problem = ControlProblem<double>;

/// @throws InvalidArgument("problem.<field>") when M / v is empty.
void require_given(const char* field, const Eigen::MatrixXd& M, const char* controller);
void require_given(const char* field, const Eigen::VectorXd& v, const char* controller);
/// @throws InvalidArgument("problem.h") unless h is finite and > 0.
void require_sampling(double h, const char* controller);

/// Active designs: the disturbance input may be omitted (no disturbance channel).
Eigen::MatrixXd disturbance_input(const Problem& p);

/// u_min / u_max, when given, become the saturation of c (both are then required).
void apply_limits(const Problem& p, AdaptiveController<double>& c);

/// Sizes of the inputs a semi-active scenario feeds (the Lyapunov switching
/// law reads the measured load parameters); comparators accept and ignore them.
Eigen::Index semi_active_parameter_size(const Problem& p);
/// A, bilinear, u_min, u_max must be given.
void require_semi_active(const Problem& p, const char* controller);

/// The option block of `controller` in p.options (default if absent).
/// @throws InvalidArgument("problem.options[\"<controller>\"]") naming the
///         expected type when the entry holds another one.
template <typename Options>
Options options(const Problem& p, const char* controller, const char* type_name) {
  const auto it = p.options.find(controller);
  if (it != p.options.end() && it->second.has_value() && it->second.type() != typeid(Options))
    throw InvalidArgument(std::string("problem.options[\"") + controller + "\"]",
                          std::string("must hold a ") + type_name + ", the option block of controller '" +
                              controller + "'");
  return p.options_for<Options>(controller);
}

}  // namespace detail
}  // namespace registry
}  // namespace adastab
