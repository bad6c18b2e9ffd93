// An outside program that links adastab::simulation: integrate the damped
// oscillator y'' + 0.2 y' + 4 y = 0 with CVODE and compare with its closed
// form. The program itself includes no SUNDIALS header.
#include <adastab/simulate/cvode_integrator.hpp>

#include <cmath>
#include <iostream>

int main() {
  using V = Eigen::VectorXd;
  adastab::simulate::CvodeOptions o;
  o.relative_tolerance = 1e-10;
  o.absolute_tolerance = 1e-12;
  adastab::simulate::CvodeIntegrator cv(
      2,
      [](double, const Eigen::Ref<const V>& y, Eigen::Ref<V> yd) {
        yd(0) = y(1);
        yd(1) = -4.0 * y(0) - 0.2 * y(1);
      },
      o);
  V y(2);
  y << 1.0, 0.0;
  cv.reinit(0.0, y);
  const double t = 3.0;
  cv.integrate_to(t, y);
  // y(t) = e^{-0.1 t} (cos(wd t) + 0.1/wd sin(wd t)), wd = sqrt(4 - 0.01).
  const double wd = std::sqrt(3.99);
  const double exact = std::exp(-0.1 * t) * (std::cos(wd * t) + 0.1 / wd * std::sin(wd * t));
  const double err = std::abs(y(0) - exact);
  if (!(err < 1e-7)) return 1;
  std::cout << "consumer_simulation: ok (|y(3) - exact| = " << err << ")\n";
  return 0;
}
