#pragma once
// The bodies of the Plant interface's members (plant.hpp).
#include <string>

#include "adastab/simulate/plant.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
Plant<Scalar>::Plant(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny)
    : n_(n), m_(m), nz_(nz), ny_(ny) {
  if (n < 1) throw DimensionError("n", "(state size) must be >= 1");
  if (m < 0) throw DimensionError("m", "(input size) must be >= 0");
  if (nz < 0) throw DimensionError("nz", "(disturbance size) must be >= 0");
  if (ny < 0) throw DimensionError("ny", "(output size) must be >= 0");
  x_ = Vector::Zero(n);
  Q_ = Matrix::Identity(n, n);
  R_ = Matrix::Identity(m, m);
  u_offset_ = Vector::Zero(m);
  u_work_ = Vector::Zero(m);
  Ru_work_ = Vector::Zero(m);
}

template <typename Scalar>
const char* Plant<Scalar>::name() const noexcept {
  return "plant";
}

template <typename Scalar>
bool Plant<Scalar>::is_linear() const noexcept {
  return false;
}

template <typename Scalar>
void Plant<Scalar>::set_state(const ConstRef& x) {
  require_size("x", x, n_, 1);
  require_finite("x", x);
  x_ = x;
  on_discontinuity();
}

template <typename Scalar>
void Plant<Scalar>::set_cost_weights(const Matrix& Q, const Matrix& R, const Vector& u_offset) {
  require_size("Q", Q, n_, n_);
  require_size("R", R, m_, m_);
  require_finite("Q", Q);
  require_finite("R", R);
  require_positive_semidefinite("Q", Q);
  require_positive_semidefinite("R", R);
  if (u_offset.size() != 0) {
    require_size("u_offset", u_offset, m_, 1);
    require_finite("u_offset", u_offset);
  }
  Q_ = (Q + Q.transpose()) / Scalar(2);
  R_ = (R + R.transpose()) / Scalar(2);
  u_offset_ = u_offset.size() != 0 ? u_offset : Vector::Zero(m_);
  on_cost_weights_changed();
}

template <typename Scalar>
StepCost<Scalar> Plant<Scalar>::advance(Scalar t, Scalar h, const ConstRef& u, const ConstRef& z_begin,
                                        const ConstRef& z_end) {
  require_positive("h", h);
  require_size("u", u, m_, 1);
  require_size("z_begin", z_begin, nz_, 1);
  require_size("z_end", z_end, nz_, 1);
  StepCost<Scalar> c;
  c.state_cost = do_advance(t, h, u, z_begin, z_end, x_);
  if (m_ > 0) {
    u_work_.noalias() = u + u_offset_;
    Ru_work_.noalias() = R_ * u_work_;
    c.input_cost = h * u_work_.dot(Ru_work_);
  }
  return c;
}

template <typename Scalar>
void Plant<Scalar>::output(Scalar t, const ConstRef& u, const ConstRef& z, Eigen::Ref<Vector> y) const {
  require_size("u", u, m_, 1);
  require_size("z", z, nz_, 1);
  require_size("y", y, ny_, 1);
  do_output(t, x_, u, z, y);
}

template <typename Scalar>
void Plant<Scalar>::derivative(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z,
                               Eigen::Ref<Vector> dx) const {
  (void)t, (void)x, (void)u, (void)z, (void)dx;
  throw InvalidArgument("plant", std::string("'") + name() +
                                     "' has no continuous dynamics f (it advances itself)");
}

template <typename Scalar>
void Plant<Scalar>::prepare(Scalar h) {
  require_positive("h", h);
}

template <typename Scalar>
void Plant<Scalar>::on_discontinuity() {}

template <typename Scalar>
void Plant<Scalar>::on_cost_weights_changed() {}

}  // namespace simulate
}  // namespace adastab
