// adastab/identify/multi_channel.hpp -- one AR model per measured disturbance.
//
// Thesis Sec. 5.1, Eq. (5.30): the drill string with two frictions has a
// disturbance vector z = [T_2, T_1]' entering through B_z2 (Eq. (5.31)). Each
// channel j is identified by its own SlidingArIdentifier (Algorithm 3.1) and
// the disturbance model (3.8) is the block-diagonal stack
//     A_z = blkdiag(A_z1, ..., A_zm),  C_z = blkdiag(C_z1, ..., C_zm),
//     x_z0 = [x_z0,1; ...; x_z0,m],
// so row j of C_z picks the newest sample of channel j: z~ = C_z x_z has one
// entry per channel, matching the columns of B_z2.
//
// The stacked model exists only when every channel has a model (ready());
// until then a controller uses its no-disturbance law (Eq. (3.29)). Storage
// for sum_j n_max,j is preallocated; update() does not allocate.
//
// @throws (constructor) InvalidArgument "channels" (empty) or any channel's
//   option error; update(): DimensionError "z" (wrong size), InvalidArgument
//   "z" (non-finite entry; no channel is updated -- strong guarantee).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"

namespace adastab {
namespace identify {

template <typename Scalar>
class MultiChannelArIdentifier {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  explicit MultiChannelArIdentifier(const std::vector<SlidingArOptions<Scalar>>& channels);
  MultiChannelArIdentifier(Eigen::Index channels, const SlidingArOptions<Scalar>& options);

  Eigen::Index channels() const { return static_cast<Eigen::Index>(id_.size()); }
  const SlidingArIdentifier<Scalar>& channel(Eigen::Index j) const {
    return id_.at(static_cast<std::size_t>(j));
  }
  bool ready() const { return ready_; }
  /// Sum of the selected orders (0 when not ready).
  Eigen::Index order() const { return order_; }
  auto A_z() const { return A_.topLeftCorner(order_, order_); }
  auto C_z() const { return C_.leftCols(order_); }
  auto x_z0() const { return x_.head(order_); }
  /// max_j rho(A_zj) = rho(A_z).
  Scalar spectral_radius() const { return rho_; }

  /// Feeds one sample per channel; returns ready(). (A contiguous vector --
  /// VectorX, fixed-size, Map, Ref, column block -- is bound without a copy.)
  template <typename Derived>
  bool update(const Eigen::MatrixBase<Derived>& z) {
    return update_samples(detail::as_vector(z));
  }

 private:
  bool update_samples(const Eigen::Ref<const Vector>& z);
  static std::vector<SlidingArOptions<Scalar>> make(Eigen::Index channels,
                                                    const SlidingArOptions<Scalar>& o);

  std::vector<SlidingArIdentifier<Scalar>> id_;
  Matrix A_, C_;
  Vector x_;
  Eigen::Index order_ = 0;
  bool ready_ = false;
  Scalar rho_ = Scalar(0);
};

}  // namespace identify
}  // namespace adastab

#include "adastab/identify/multi_channel_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace identify {
extern template class MultiChannelArIdentifier<double>;
}  // namespace identify
}  // namespace adastab
