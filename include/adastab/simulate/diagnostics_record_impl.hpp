#pragma once
// The bodies of DiagnosticsRecord (diagnostics_record.hpp); double:
// src/simulate/diagnostics_record.cpp.
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>

#include "adastab/simulate/diagnostics_record.hpp"

namespace adastab {
namespace simulate {

template <typename Scalar>
void DiagnosticsRecord<Scalar>::configure(Eigen::Index channels, Eigen::Index capacity) {
  if (channels < 0 || capacity < 0) throw DimensionError("configure", "sizes must be >= 0");
  channels_ = channels;
  data_.resize(capacity, columns());
  rows_ = 0;
  shares_ = FallbackShares{};
}

template <typename Scalar>
void DiagnosticsRecord<Scalar>::write_row(Eigen::Index k, const Diagnostics& d) {
  const bool model = d.ar_order > 0;
  data_(k, 0) = Scalar(d.ar_order);
  for (Eigen::Index j = 0; j < channels_; ++j) data_(k, 1 + j) = model ? Scalar(d.channel_orders(j)) : Scalar(0);
  data_(k, channels_ + 1) = d.disturbance_model_radius;
  data_(k, channels_ + 2) = d.closed_loop_radius;
  data_(k, channels_ + 3) = d.alpha;
  data_(k, channels_ + 4) = Scalar(static_cast<int>(d.fallback_reason));
}

template <typename Scalar>
void DiagnosticsRecord<Scalar>::append(const Diagnostics& d) {
  if (rows_ >= data_.rows()) throw DimensionError("append", "diagnostics record capacity exceeded");
  if (d.channel_orders.size() != channels_)
    throw DimensionError("append", "the diagnostics report " + std::to_string(d.channel_orders.size()) +
                                       " channel orders, the record was configured for " +
                                       std::to_string(channels_));
  write_row(rows_, d);
  ++rows_;
}

template <typename Scalar>
void DiagnosticsRecord<Scalar>::set_last(const Diagnostics& d) {
  if (rows_ == 0) throw DimensionError("set_last", "the diagnostics record is empty");
  if (d.channel_orders.size() != channels_)
    throw DimensionError("set_last", "channel count differs from the configured one");
  write_row(rows_ - 1, d);
  ++shares_.updates;
  if (d.fallback_active) ++shares_.fallback;
  const int code = static_cast<int>(d.fallback_reason);
  if (code >= 0 && code < fallback_reason_count) ++shares_.by_reason[static_cast<std::size_t>(code)];
}

template <typename Scalar>
std::vector<std::string> DiagnosticsRecord<Scalar>::column_names() const {
  std::vector<std::string> c{"ar_order"};
  for (Eigen::Index j = 0; j < channels_; ++j) c.push_back("ar_order_" + std::to_string(j + 1));
  c.insert(c.end(), {"rho_z", "rho_cl", "alpha", "fallback_reason"});
  return c;
}

template <typename Scalar>
void DiagnosticsRecord<Scalar>::write_csv(const std::string& path, const Eigen::Ref<const Vector>& time,
                                          int stride) const {
  if (stride < 1) throw InvalidArgument("stride", "must be >= 1");
  if (time.size() != rows_)
    throw DimensionError("time", "has " + std::to_string(time.size()) + " entries, the record " +
                                     std::to_string(rows_) + " rows");
  std::ofstream out(path);
  if (!out) throw IoError(path, std::string("cannot open for writing: ") + std::strerror(errno));
  out << "t";
  for (const auto& n : column_names()) out << ',' << n;
  out << '\n';
  out.precision(std::numeric_limits<Scalar>::max_digits10);
  for (Eigen::Index k = 0; k < rows_; ++k) {
    if (k % stride != 0 && k + 1 != rows_) continue;
    out << static_cast<long double>(time(k));
    for (Eigen::Index j = 0; j < columns(); ++j) out << ',' << static_cast<long double>(data_(k, j));
    out << '\n';
  }
  out.flush();
  if (!out) throw IoError(path, "cannot write: write failed");
}

}  // namespace simulate
}  // namespace adastab
