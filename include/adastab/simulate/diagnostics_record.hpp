// adastab/simulate/diagnostics_record.hpp -- what the controller reported at
// every sampling instant of a simulation: the identified disturbance model,
// the shift in use and the fallback law, beside the Recorder's signals.
//
// An adaptive run is trusted (or debugged) by watching its identification
// over time: which AR order FPE selected (Eq. (3.19)), how close the model's
// spectral radius rho(A_z) came to 1 (Eq. (3.37)), which alpha the shift of
// Algorithm 3.4 step 7 applied (alpha = beta / rho(A_z) when rho >= beta),
// and how often the controller left its nominal law, and why.
//
// One row per sampling instant t_k, aligned with the Recorder's rows:
//   ar_order          total identified order (ControllerDiagnostics::ar_order;
//                     0 while no model is used)
//   ar_order_1 ..     the order selected for disturbance channel j (0 while
//                     ar_order is 0); one column per channel of
//                     ControllerDiagnostics::channel_orders (none for a
//                     controller that identifies nothing)
//   rho_z             rho(A_z) of the identified discrete model (0: none)
//   rho_cl            the applied law's closed-loop spectral radius as the
//                     controller defines it (0 where not defined)
//   alpha             the shift in use (discrete: (0, 1], 1 = none;
//                     continuous Lyapunov switching: <= 0)
//   fallback_reason   the FallbackReason's integer code (0 = None, nominal
//                     law; codes and keys: control/adaptive_controller.hpp)
// Row k holds the diagnostics after the controller's update at t_k. The last
// row of a completed run (t_N, where no update happens) and a row recorded
// before a run stopped repeat the previous update's values; fallback_shares()
// counts updates only.
//
// Storage is preallocated by configure(); append() and set_last() never
// allocate, so the loop stays allocation-free.
//
// @throws adastab::DimensionError configure() with negative sizes; append()
//                                 beyond the capacity or with a channel count
//                                 other than the configured one; set_last() on
//                                 an empty record.
// @throws adastab::InvalidArgument write_csv() with stride < 1.
// @throws adastab::IoError         write_csv() cannot open or write the file.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace simulate {

/// Shares of controller updates under each law.
struct FallbackShares {
  long long updates = 0;   ///< controller updates counted
  long long fallback = 0;  ///< of which under a fallback law (any reason)
  /// Updates per FallbackReason code (index 0: None, the nominal law).
  std::array<long long, fallback_reason_count> by_reason{};

  /// fallback / updates (0 with no update).
  double fallback_share() const noexcept;
  /// by_reason[r] / updates (0 with no update).
  double share(FallbackReason r) const noexcept;
};

template <typename Scalar>
class DiagnosticsRecord {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ConstBlock = Eigen::Block<const Matrix>;
  using ConstColumn = Eigen::Map<const Vector>;
  using Diagnostics = ControllerDiagnostics<Scalar>;

  DiagnosticsRecord() = default;

  /// Sizes the storage for `channels` disturbance channels and `capacity`
  /// rows (allocates) and clears the record.
  void configure(Eigen::Index channels, Eigen::Index capacity);

  /// Appends a row holding `d` (a sampling instant before its update). No
  /// allocation. @throws DimensionError (capacity, channel count).
  void append(const Diagnostics& d);
  /// Overwrites the last row with `d`, the diagnostics of the update at that
  /// instant, and counts the update in fallback_shares(). No allocation.
  void set_last(const Diagnostics& d);

  Eigen::Index size() const noexcept { return rows_; }
  bool empty() const noexcept { return rows_ == 0; }
  Eigen::Index channels() const noexcept { return channels_; }
  Eigen::Index columns() const noexcept { return channels_ + 5; }

  ConstColumn ar_order() const { return column(0); }
  /// size() x channels(): the selected order per channel.
  ConstBlock channel_orders() const { return data_.block(0, 1, rows_, channels_); }
  ConstColumn disturbance_model_radius() const { return column(channels_ + 1); }
  ConstColumn closed_loop_radius() const { return column(channels_ + 2); }
  ConstColumn alpha() const { return column(channels_ + 3); }
  /// FallbackReason codes as numbers (0 = nominal law).
  ConstColumn fallback_reason() const { return column(channels_ + 4); }
  /// The whole table (size() x columns()), in column_names() order.
  ConstBlock table() const { return data_.topRows(rows_); }
  /// ar_order, ar_order_1 .. ar_order_<channels>, rho_z, rho_cl, alpha, fallback_reason.
  std::vector<std::string> column_names() const;

  /// Shares of the updates recorded by set_last() under each law.
  const FallbackShares& fallback_shares() const noexcept { return shares_; }

  /// Writes t (from `time`, size() entries) and every column, every
  /// stride-th row and the last. @throws InvalidArgument, DimensionError
  /// (time of the wrong size), IoError.
  void write_csv(const std::string& path, const Eigen::Ref<const Vector>& time, int stride = 1) const;

 private:
  ConstColumn column(Eigen::Index j) const { return ConstColumn(data_.data() + j * data_.rows(), rows_); }
  void write_row(Eigen::Index k, const Diagnostics& d);

  Eigen::Index channels_ = 0;
  Matrix data_;
  Eigen::Index rows_ = 0;
  FallbackShares shares_;
};

}  // namespace simulate
}  // namespace adastab

#include "adastab/simulate/diagnostics_record_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace simulate {
extern template class DiagnosticsRecord<double>;
}  // namespace simulate
}  // namespace adastab
