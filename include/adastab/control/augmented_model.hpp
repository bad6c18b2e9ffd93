// adastab/control/augmented_model.hpp -- the plant of the AR-LQR controllers
// and the augmented model of Eq. (3.24), shared by ar_lqr_finite.hpp and
// ar_lqr_infinite.hpp.
//
//  * DiscretePlant: x(k+1) = Ad x(k) + Bd u(k) + Bzd z(k), Eq. (3.21); either
//    given directly or obtained once from the continuous plant
//    x' = A x + B u + Bz z by the zero-order hold of Eq. (3.22)
//    (DiscretePlant::from_continuous, which calls adastab::discretize::zoh).
//  * augment(plant, A_z, C_z, Q): the augmented model of Eq. (3.24) and the
//    weight of Eq. (3.25),
//        A~ = [[Ad, Bzd C_z], [0, A_z]],  B~ = [Bd; 0],  Q~ = blkdiag(Q, 0),
//    with the augmented state x~ = [x; x_z]. The structured controllers never
//    form it (they work on the blocks, see docs/controllers_ar_lqr.md); the
//    naive reference paths and the tests do.
//  * ArDisturbanceHistory (internal): the newest n_max samples of every
//    disturbance channel, newest first, so that a kept (last valid) law can be
//    applied to the current samples even when the identified order changed.
//
// Preconditions (checked; argument names as below): Ad square non-empty, Bd
// with Ad's rows and >= 1 column, Bzd with Ad's rows and >= 1 column, all
// finite; for augment(): A_z square, C_z with A_z's columns and Bzd's columns
// rows, Q n x n.
// @throws adastab::DimensionError / adastab::InvalidArgument naming the argument.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/discretize/zoh.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"

namespace adastab {
namespace control {

/// Which implementation of an AR-LQR controller computes the gain.
enum class ArLqrPath {
  Structured,  ///< block-structured exact update (default; allocation-free)
  Naive,       ///< full augmented solve of order n + n_z (reference; allocates)
};

/// Discrete plant of Eq. (3.21) with its sampling period h (h = 0: unknown,
/// only informational).
template <typename Scalar>
struct DiscretePlant {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix Ad;   ///< n x n
  Matrix Bd;   ///< n x m
  Matrix Bzd;  ///< n x n_d (one column per measured disturbance channel)
  Scalar h = Scalar(0);

  /// Zero-order hold of x' = A x + B u + Bz z with period h, Eq. (3.22).
  /// @throws as adastab::discretize::zoh (InvalidArgument "h" when h <= 0, ...).
  template <typename DA, typename DB, typename DZ>
  static DiscretePlant from_continuous(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                       const Eigen::MatrixBase<DZ>& Bz, Scalar h) {
    require_positive("h", h);
    auto d = discretize::zoh(A, B, Bz, h);
    DiscretePlant p;
    p.Ad = std::move(d.Ad);
    p.Bd = std::move(d.Bd);
    p.Bzd = std::move(d.Bzd);
    p.h = h;
    return p;
  }

  Eigen::Index states() const { return Ad.rows(); }
  Eigen::Index inputs() const { return Bd.cols(); }
  Eigen::Index channels() const { return Bzd.cols(); }
};

/// Validates a DiscretePlant (names "plant.Ad", "plant.Bd", "plant.Bzd").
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

/// The augmented model of Eq. (3.24)-(3.25).
template <typename Scalar>
struct AugmentedModel {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix A;  ///< [[Ad, Bzd C_z], [0, A_z]]
  Matrix B;  ///< [Bd; 0]
  Matrix Q;  ///< blkdiag(Q, 0)
};

/// A~, B~, Q~ of Eq. (3.24)-(3.25) for the disturbance model (A_z, C_z)
/// (C_z: n_d x n_z, row j picks the output of channel j).
template <typename Scalar, typename DA, typename DC, typename DQ>
AugmentedModel<Scalar> augment(const DiscretePlant<Scalar>& p, const Eigen::MatrixBase<DA>& A_z,
                               const Eigen::MatrixBase<DC>& C_z, const Eigen::MatrixBase<DQ>& Q) {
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

namespace detail {

/// Per-channel identifier options: empty -> defaults for every channel; one
/// entry -> the same for every channel; else one per channel. Checks the
/// window conditions of Eq. (3.16) and Algorithm 3.1 with the controller's
/// argument names (the identifier itself additionally requires
/// min_samples >= 2 n_max + 1 for a finite FPE, and throws naming
/// "min_samples").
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

/// The newest n_max samples of every channel, newest first (the companion
/// state x_z0 of Eq. (3.18) for any order <= n_max). No allocation after
/// construction.
template <typename Scalar>
class ArDisturbanceHistory {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  ArDisturbanceHistory() = default;
  ArDisturbanceHistory(Eigen::Index channels, Eigen::Index n_max) : h_(Matrix::Zero(n_max, channels)) {}
  template <typename Derived>
  void push(const Eigen::MatrixBase<Derived>& z) {
    const Eigen::Index n = h_.rows();
    for (Eigen::Index j = 0; j < h_.cols(); ++j) {
      for (Eigen::Index i = n - 1; i > 0; --i) h_(i, j) = h_(i - 1, j);
      h_(0, j) = z(j);
    }
  }
  void clear() { h_.setZero(); }
  /// Newest `order` samples of channel j, newest first.
  auto channel(Eigen::Index j, Eigen::Index order) const { return h_.col(j).head(order); }

 private:
  Matrix h_;
};

}  // namespace detail
}  // namespace control
}  // namespace adastab
