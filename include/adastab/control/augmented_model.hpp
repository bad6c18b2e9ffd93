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
    return discretise(A.derived(), B.derived(), Bz.derived(), h);
  }

  Eigen::Index states() const { return Ad.rows(); }
  Eigen::Index inputs() const { return Bd.cols(); }
  Eigen::Index channels() const { return Bzd.cols(); }

 private:
  /// from_continuous() on dense operands (defined in augmented_model_impl.hpp).
  static DiscretePlant discretise(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Matrix>& B,
                                  const Eigen::Ref<const Matrix>& Bz, Scalar h);
};

/// Validates a DiscretePlant (names "plant.Ad", "plant.Bd", "plant.Bzd").
template <typename Scalar>
void validate_plant(const DiscretePlant<Scalar>& p);

/// The augmented model of Eq. (3.24)-(3.25).
template <typename Scalar>
struct AugmentedModel {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Matrix A;  ///< [[Ad, Bzd C_z], [0, A_z]]
  Matrix B;  ///< [Bd; 0]
  Matrix Q;  ///< blkdiag(Q, 0)
};

namespace detail {
/// augment() on dense operands (defined in augmented_model_impl.hpp).
template <typename Scalar>
AugmentedModel<Scalar> augment(const DiscretePlant<Scalar>& p,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& A_z,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& C_z,
                               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& Q);
}  // namespace detail

/// A~, B~, Q~ of Eq. (3.24)-(3.25) for the disturbance model (A_z, C_z)
/// (C_z: n_d x n_z, row j picks the output of channel j).
template <typename Scalar, typename DA, typename DC, typename DQ>
AugmentedModel<Scalar> augment(const DiscretePlant<Scalar>& p, const Eigen::MatrixBase<DA>& A_z,
                               const Eigen::MatrixBase<DC>& C_z, const Eigen::MatrixBase<DQ>& Q) {
  return detail::augment<Scalar>(p, A_z.derived(), C_z.derived(), Q.derived());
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
    bool need_spectral_radius);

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

#include "adastab/control/augmented_model_impl.hpp"  // bodies: other Scalar types instantiate implicitly
namespace adastab {
namespace control {
extern template struct DiscretePlant<double>;
extern template void validate_plant<double>(const DiscretePlant<double>&);
namespace detail {
extern template AugmentedModel<double> augment<double>(const DiscretePlant<double>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                                       const Eigen::Ref<const Eigen::MatrixXd>&);
extern template std::vector<identify::SlidingArOptions<double>> channel_options<double>(
    const std::vector<identify::SlidingArOptions<double>>&, Eigen::Index, bool);
}  // namespace detail
}  // namespace control
}  // namespace adastab
