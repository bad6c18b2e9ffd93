#pragma once
// The bodies of FunctionController (function_controller.hpp).
#include "adastab/simulate/function_controller.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
FunctionController<Scalar>::FunctionController(Eigen::Index n, Eigen::Index m, Law law,
                                               Eigen::Index n_disturbances, Eigen::Index n_parameters,
                                               Eigen::Index n_measurements, std::string name)
    : Base(check_size("n", n), check_size("m", m), check_size("n_disturbances", n_disturbances),
           check_size("n_parameters", n_parameters)),
      law_(std::move(law)), name_(std::move(name)) {
  if (!law_) throw InvalidArgument("law", "must be callable");
  this->set_measurement_size(check_size("n_measurements", n_measurements));
}

template <typename Scalar>
auto FunctionController<Scalar>::state_feedback(const Matrix& K, std::string name) -> FunctionController {
  if (K.size() == 0) throw DimensionError("K", "must not be empty");
  require_finite("K", K);
  return FunctionController(
      K.cols(), K.rows(), [K](const Input& in, Eigen::Ref<Vector> u) { u.noalias() = -K * in.state; }, 0, 0,
      0, std::move(name));
}

template <typename Scalar>
auto FunctionController<Scalar>::open_loop(Eigen::Index m,
                                           std::function<void(Scalar t, Eigen::Ref<Vector> u)> signal,
                                           std::string name) -> FunctionController {
  if (!signal) throw InvalidArgument("signal", "must be callable");
  return FunctionController(
      0, m, [signal](const Input& in, Eigen::Ref<Vector> u) { signal(in.time, u); }, 0, 0, 0, std::move(name));
}

template <typename Scalar>
const char* FunctionController<Scalar>::name() const noexcept {
  return name_.c_str();
}

template <typename Scalar>
void FunctionController<Scalar>::compute_control(const Input& in, Eigen::Ref<Vector> u) {
  law_(in, u);
}

template <typename Scalar>
void FunctionController<Scalar>::fallback_control(const Input&, Eigen::Ref<Vector> u) {
  u.setZero();
}

template <typename Scalar>
Eigen::Index FunctionController<Scalar>::check_size(const char* what, Eigen::Index v) {
  if (v < 0) throw DimensionError(what, "must be >= 0");
  return v;
}

}  // namespace simulate
}  // namespace adastab
