// adastab/simulate/function_controller.hpp -- a control law given as a
// callable, wrapped in the AdaptiveController interface so that the loop can
// drive it: open-loop signals u(t), a fixed gain u = -K x, a user's own law.
//
//   FunctionController<double> c(n, m, [](const ControllerInput<double>& in, Eigen::Ref<Eigen::VectorXd> u) {
//     u = -K * in.state; });
//   auto lqr = FunctionController<double>::state_feedback(K);          // u = -K x
//   auto sig = FunctionController<double>::open_loop(m, [](double t, Eigen::Ref<Eigen::VectorXd> u) { ... });
//
// The law must write every entry of u and should not allocate (the loop's
// hot path). Its fallback (after a non-finite result) is u = 0.
//
// @throws adastab::DimensionError  negative sizes; K empty.
// @throws adastab::InvalidArgument an empty law; K not finite.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <utility>

#include "adastab/control/adaptive_controller.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
class FunctionController final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;
  using Law = std::function<void(const Input& in, Eigen::Ref<Vector> u)>;

  /// A law reading state_size = n states, n_disturbances disturbance samples,
  /// n_parameters parameters and n_measurements sensor outputs (any may be 0).
  FunctionController(Eigen::Index n, Eigen::Index m, Law law, Eigen::Index n_disturbances = 0,
                     Eigen::Index n_parameters = 0, Eigen::Index n_measurements = 0,
                     std::string name = "FunctionController")
      : Base(check_size("n", n), check_size("m", m), check_size("n_disturbances", n_disturbances),
             check_size("n_parameters", n_parameters)),
        law_(std::move(law)), name_(std::move(name)) {
    if (!law_) throw InvalidArgument("law", "must be callable");
    this->set_measurement_size(check_size("n_measurements", n_measurements));
  }

  /// u = -K x (the library's sign convention).
  static FunctionController state_feedback(const Matrix& K, std::string name = "StateFeedback") {
    if (K.size() == 0) throw DimensionError("K", "must not be empty");
    require_finite("K", K);
    return FunctionController(
        K.cols(), K.rows(), [K](const Input& in, Eigen::Ref<Vector> u) { u.noalias() = -K * in.state; }, 0, 0,
        0, std::move(name));
  }

  /// u = signal(t), reading no measurement.
  static FunctionController open_loop(Eigen::Index m, std::function<void(Scalar t, Eigen::Ref<Vector> u)> signal,
                                      std::string name = "OpenLoop") {
    if (!signal) throw InvalidArgument("signal", "must be callable");
    return FunctionController(
        0, m, [signal](const Input& in, Eigen::Ref<Vector> u) { signal(in.time, u); }, 0, 0, 0, std::move(name));
  }

  const char* name() const noexcept override { return name_.c_str(); }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override { law_(in, u); }
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override { u.setZero(); }

 private:
  static Eigen::Index check_size(const char* what, Eigen::Index v) {
    if (v < 0) throw DimensionError(what, "must be >= 0");
    return v;
  }
  Law law_;
  std::string name_;
};

}  // namespace simulate
}  // namespace adastab
