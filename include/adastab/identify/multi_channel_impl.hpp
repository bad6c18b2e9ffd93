#pragma once
// adastab/identify/multi_channel_impl.hpp -- the member bodies of MultiChannelArIdentifier
// (Eq. (5.30); see multi_channel.hpp).

#include <Eigen/Dense>
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"
#include "adastab/identify/multi_channel.hpp"

namespace adastab {
namespace identify {

template <typename Scalar>
MultiChannelArIdentifier<Scalar>::MultiChannelArIdentifier(const std::vector<SlidingArOptions<Scalar>>& channels) {
  if (channels.empty()) throw InvalidArgument("channels", "must not be empty");
  Eigen::Index total = 0;
  for (const auto& o : channels) {
    id_.emplace_back(o);
    total += o.n_max;
  }
  A_ = Matrix::Zero(total, total);
  C_ = Matrix::Zero(static_cast<Eigen::Index>(channels.size()), total);
  x_ = Vector::Zero(total);
}

template <typename Scalar>
MultiChannelArIdentifier<Scalar>::MultiChannelArIdentifier(Eigen::Index channels,
                                                           const SlidingArOptions<Scalar>& options)
    : MultiChannelArIdentifier(make(channels, options)) {}

template <typename Scalar>
bool MultiChannelArIdentifier<Scalar>::update_samples(const Eigen::Ref<const Vector>& z) {
  if (z.size() != channels())
    throw DimensionError("z", "must have one entry per channel (" + std::to_string(channels()) + ")");
  if (!z.allFinite()) throw InvalidArgument("z", "must have finite entries (samples rejected, state unchanged)");
  bool all = true;
  for (std::size_t j = 0; j < id_.size(); ++j)
    all = id_[j].update(z(static_cast<Eigen::Index>(j))).has_model() && all;
  ready_ = all;
  if (!all) {
    order_ = 0;
    rho_ = Scalar(0);
    return false;
  }
  const Eigen::Index used = order_;
  Eigen::Index total = 0;
  for (const auto& id : id_) total += id.model().order();
  // Clear only the previously used corner: the rest is already zero.
  const Eigen::Index clear = std::max(used, total);
  A_.topLeftCorner(clear, clear).setZero();
  C_.leftCols(clear).setZero();
  Eigen::Index off = 0;
  rho_ = Scalar(0);
  for (std::size_t j = 0; j < id_.size(); ++j) {
    const auto& m = id_[j].model();
    const Eigen::Index n = m.order();
    A_.block(off, off, n, n) = m.A_z();
    C_(static_cast<Eigen::Index>(j), off) = Scalar(1);
    x_.segment(off, n) = m.x_z0();
    rho_ = std::max(rho_, m.spectral_radius());
    off += n;
  }
  order_ = total;
  return true;
}

template <typename Scalar>
auto MultiChannelArIdentifier<Scalar>::make(Eigen::Index channels, const SlidingArOptions<Scalar>& o)
    -> std::vector<SlidingArOptions<Scalar>> {
  if (channels < 1) throw InvalidArgument("channels", "must be >= 1");
  return std::vector<SlidingArOptions<Scalar>>(static_cast<std::size_t>(channels), o);
}

}  // namespace identify
}  // namespace adastab
