#pragma once
// Bodies of augmented_model.hpp (zoh plant, validation, Eq. (3.24)); double: src/control/augmented_model.cpp.

#include <string>
#include <utility>
#include <vector>

#include "adastab/control/augmented_model.hpp"

namespace adastab {
namespace control {

template <typename Scalar>
auto DiscretePlant<Scalar>::discretise(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Matrix>& B,
                                       const Eigen::Ref<const Matrix>& Bz, Scalar h) -> DiscretePlant {
  require_positive("h", h);
  auto d = discretize::zoh(A, B, Bz, h);
  DiscretePlant p;
  p.Ad = std::move(d.Ad);
  p.Bd = std::move(d.Bd);
  p.Bzd = std::move(d.Bzd);
  p.h = h;
  return p;
}

template <typename Scalar>
void validate_plant(const DiscretePlant<Scalar>& p) {
  require_square("plant.Ad", p.Ad);
  const Eigen::Index n = p.Ad.rows();
  if (p.Bd.rows() != n || p.Bd.cols() < 1)
    throw DimensionError("plant.Bd", "must have " + std::to_string(n) + " rows and >= 1 column (is " +
                                         adastab::detail::dims(p.Bd.rows(), p.Bd.cols()) + ")");
  if (p.Bzd.rows() != n || p.Bzd.cols() < 1)
    throw DimensionError("plant.Bzd", "must have " + std::to_string(n) +
                                          " rows and >= 1 column, one per disturbance channel (is " +
                                          adastab::detail::dims(p.Bzd.rows(), p.Bzd.cols()) + ")");
  require_finite("plant.Ad", p.Ad);
  require_finite("plant.Bd", p.Bd);
  require_finite("plant.Bzd", p.Bzd);
  if (!(p.h >= Scalar(0)) || !std::isfinite(static_cast<double>(p.h)))
    throw InvalidArgument("plant.h", "must be finite and >= 0 (0: unknown)");
}

namespace detail {

template <typename Scalar>
AugmentedModel<Scalar> augment(const DiscretePlant<Scalar>& p,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& A_z,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& C_z,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Q) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  validate_plant(p);
  const Eigen::Index n = p.states(), m = p.inputs(), nz = A_z.rows();
  require_square("A_z", A_z);
  require_size("C_z", C_z, p.channels(), nz);
  require_size("Q", Q, n, n);
  AugmentedModel<Scalar> a;
  a.A = Matrix::Zero(n + nz, n + nz);
  a.A.topLeftCorner(n, n) = p.Ad;
  a.A.topRightCorner(n, nz).noalias() = p.Bzd * C_z;
  a.A.bottomRightCorner(nz, nz) = A_z;
  a.B = Matrix::Zero(n + nz, m);
  a.B.topRows(n) = p.Bd;
  a.Q = Matrix::Zero(n + nz, n + nz);
  a.Q.topLeftCorner(n, n) = Q;
  return a;
}

template <typename Scalar>
std::vector<identify::SlidingArOptions<Scalar>> channel_options(
    const std::vector<identify::SlidingArOptions<Scalar>>& given, Eigen::Index channels,
    bool need_spectral_radius) {
  std::vector<identify::SlidingArOptions<Scalar>> out;
  if (given.empty()) {
    out.assign(static_cast<std::size_t>(channels), identify::SlidingArOptions<Scalar>{});
  } else if (given.size() == 1) {
    out.assign(static_cast<std::size_t>(channels), given.front());
  } else if (static_cast<Eigen::Index>(given.size()) == channels) {
    out = given;
  } else {
    throw DimensionError("options.identifier", "must have 0, 1 or " + std::to_string(channels) +
                                                   " entries (one per disturbance channel), has " +
                                                   std::to_string(given.size()));
  }
  for (auto& o : out) {
    if (o.n_max < 1) throw InvalidArgument("options.identifier.n_max", "must be >= 1");
    if (o.min_samples < o.n_max + 1)
      throw InvalidArgument("options.identifier.min_samples",
                            "(S_min) must be >= n_max + 1, Eq. (3.16) (is " + std::to_string(o.min_samples) +
                                ", n_max = " + std::to_string(o.n_max) + ")");
    if (o.capacity < o.min_samples)
      throw InvalidArgument("options.identifier.capacity", "(S) must be >= min_samples (S_min)");
    if (!need_spectral_radius) o.compute_spectral_radius = false;
  }
  return out;
}

}  // namespace detail
}  // namespace control
}  // namespace adastab
