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
                     std::string name = "FunctionController");

  /// u = -K x (the library's sign convention).
  static FunctionController state_feedback(const Matrix& K, std::string name = "StateFeedback");

  /// u = signal(t), reading no measurement.
  static FunctionController open_loop(Eigen::Index m, std::function<void(Scalar t, Eigen::Ref<Vector> u)> signal,
                                      std::string name = "OpenLoop");

  const char* name() const noexcept override;

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;
  void fallback_control(const Input& in, Eigen::Ref<Vector> u) override;

 private:
  static Eigen::Index check_size(const char* what, Eigen::Index v);
  Law law_;
  std::string name_;
};

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/function_controller_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
extern template class FunctionController<double>;
}  // namespace simulate
}  // namespace adastab
