// An outside program that links adastab::adastab (every component): the LQR
// of a damped oscillator constructed by name through the registry, one update
// of it, and the names of the other built-in controllers.
#include <adastab/registry/registry.hpp>

#include <iostream>

int main() {
  using Mat = Eigen::MatrixXd;
  adastab::ControlProblem<double> p;
  p.A = Mat(2, 2);
  p.A << 0, 1, -4, -0.2;
  p.B = Mat(2, 1);
  p.B << 0, 1;
  p.Bz = p.B;
  p.Q = Mat::Identity(2, 2);
  p.R = Mat::Identity(1, 1);
  p.h = 0.01;
  const auto registry = adastab::default_registry<double>();
  auto lqr = registry.create("lqr", p);
  const Eigen::Vector2d x(0.3, -0.1);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(lqr->disturbance_size());
  const Eigen::VectorXd u = lqr->update({0.0, x, z});
  if (!u.allFinite()) return 1;
  for (const char* name : {"ar_lqr_infinite", "lqg", "hinf"})
    if (!registry.description(name).size()) return 1;
  std::cout << "consumer: ok (" << registry.names().size() << " controllers by name, u = " << u.transpose()
            << ")\n";
  return 0;
}
