// adastab/simulate/nonlinear_plant.hpp -- a user-defined plant x' = f(t, x, u, z)
// (a lambda), y = g(t, x, u, z), integrated between samples by SUNDIALS CVODE
// (simulate/cvode_integrator.hpp: BDF, Newton, dense LU; stiff-capable).
//
// Per advance(t, h, u, z0, z1) the plant integrates the augmented system
//     x' = f(s, x, u, z(s)),   c' = x'Q x,   c(t) = 0,
//     z(s) = z0 + (s - t)/h (z1 - z0)             (first-order hold),
// from t to exactly t + h, restarting CVODE at t (the held u jumps at every
// sampling instant, so BDF history must not be carried across it). c(t + h)
// is the state-cost integral int x'Q x (docs/interpretations.md#cost-integrals: the running cost
// is integrated with the plant, not summed from samples); it is under CVODE's
// error control with the absolute tolerance cost_absolute_tolerance, so its
// error is of the order of the tolerances (test_simulate_nonlinear_plant
// measures the change when they are tightened).
//
// f must write dx for the given arguments only (no hidden state that depends
// on the order of CVODE's calls: CVODE evaluates f at trial points and
// rejects steps). A known continuous forcing F(t) belongs in f.
//
// Scalar must be double (CVODE's realtype and N_Vector are double); LinearPlant
// covers other types. NonlinearPlant<double> is compiled once in the library
// (component adastab::simulation, src/simulate/nonlinear_plant.cpp), which
// holds the member definitions: no other Scalar can be instantiated.
//
// Preconditions (checked; the exception names the argument)
// ---------------------------------------------------------
//  n >= 1, m, nz, ny >= 0; f callable; g callable when ny is given; options
//  as in CvodeIntegrator (absolute_tolerances, when given, of size n);
//  cost_absolute_tolerance finite > 0.
// @throws adastab::DimensionError, adastab::InvalidArgument  bad arguments.
// @throws adastab::simulate::CvodeError (from advance())    CVODE failed.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <memory>
#include <type_traits>

#include "adastab/simulate/cvode_integrator.hpp"
#include "adastab/simulate/plant.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar = double>
class NonlinearPlant final : public Plant<Scalar> {
  static_assert(std::is_same<Scalar, double>::value,
                "NonlinearPlant integrates with SUNDIALS CVODE, whose realtype is double");
  using Base = Plant<Scalar>;

 public:
  using typename Base::ConstRef;
  using typename Base::Matrix;
  using typename Base::Vector;
  /// dx = f(t, x, u, z).
  using Dynamics = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                      const ConstRef& z, Eigen::Ref<Vector> dx)>;
  /// y = g(t, x, u, z).
  using Output = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                    const ConstRef& z, Eigen::Ref<Vector> y)>;
  /// J = df/dx (n x n) at (t, x, u, z); optional.
  using StateJacobian = std::function<void(Scalar t, const ConstRef& x, const ConstRef& u,
                                           const ConstRef& z, Eigen::Ref<Matrix> J)>;

  /// Plant with y = x (n_y = n).
  NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Dynamics f,
                 const CvodeOptions& options = CvodeOptions());

  /// Plant with outputs y = g(t, x, u, z) of size ny.
  NonlinearPlant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny, Dynamics f,
                 Output g, const CvodeOptions& options = CvodeOptions());

  const char* name() const noexcept override;

  /// New integrator options (recreates the CVODE memory).
  /// @throws DimensionError, InvalidArgument.
  void set_options(const CvodeOptions& options);
  const CvodeOptions& options() const noexcept { return options_; }

  /// Absolute tolerance of the cost integral int x'Q x (default 1e-10).
  /// @throws InvalidArgument unless finite and > 0.
  void set_cost_absolute_tolerance(double atol);

  /// Installs the analytic Jacobian df/dx (empty: CVODE's difference quotients).
  void set_jacobian(StateJacobian J);

  /// Replaces f (a parameter change event; the integrator restarts anyway).
  void set_dynamics(Dynamics f);

  CvodeStats integrator_stats() const;

  void derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                  Eigen::Ref<Vector> dx) const override;

 protected:
  Scalar do_advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z0, const ConstRef& z1,
                    Eigen::Ref<Vector> x) override;

  void do_output(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                 Eigen::Ref<Vector> y) const override;

 private:
  static Output identity_output();
  void rhs(double t, const Eigen::Ref<const Vector>& y, Eigen::Ref<Vector> dy);
  CvodeIntegrator::Jacobian jacobian_callback();

  Dynamics f_;
  Output g_;
  StateJacobian jac_;
  CvodeOptions options_;
  double cost_atol_ = 1e-10;
  std::unique_ptr<CvodeIntegrator> integ_;
  Scalar t_begin_ = Scalar(0);
  Vector u_, z0_, dz_, z_, Qx_, y_;
  Matrix Jx_;
};

// The member definitions are in the library only (double is the one Scalar).
extern template class NonlinearPlant<double>;

}  // namespace simulate
}  // namespace adastab
