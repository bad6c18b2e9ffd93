// adastab/simulate/recorder.hpp -- the time series of a simulation at its
// sampling instants, and a CSV writer.
//
// One row per sampling instant t_k (k = 0 .. size()-1):
//   t        t_k
//   x        plant state x(t_k) (after any reset at t_k)
//   u        control applied on [t_k, t_{k+1}) (after saturation; the last
//            row repeats the control of the last interval)
//   z        plant disturbance input z(t_k)
//   y        plant outputs y(t_k) = g(t_k, x, u(t_k^-), z) (noise-free)
//   d        the disturbance samples the controller received (measured,
//            possibly noisy and delayed; empty when the controller reads none)
//   J_x      int_{t_0}^{t_k} x'Q x dt      (exact integral, see metrics.hpp)
//   E_u      int_{t_0}^{t_k} (u + u_off)' R (u + u_off) dt
//   fallback 1 when the controller's update at t_k used its fallback law
// Storage is preallocated by configure() (rows x columns matrix, one column
// per scalar signal), so append() never allocates.
//
// CSV: a header row naming the columns (t, x1.., u1.., z1.., y1.., d1..,
// J_x, E_u, fallback; or the names given by set_*_names()), then one line per
// row, full precision (max_digits10) unless told otherwise.
//
// @throws adastab::DimensionError    append() with wrong sizes or beyond the
//                                    capacity; names of the wrong count.
// @throws adastab::simulate::IoError the CSV file cannot be opened or written.
#pragma once

#include <Eigen/Dense>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace simulate {

/// A file could not be opened or written.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& what)
      : std::runtime_error("adastab: cannot write '" + path + "': " + what), path_(path) {}
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

template <typename Scalar>
class Recorder {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ConstRef = Eigen::Ref<const Vector>;
  using ConstBlock = Eigen::Block<const Matrix>;
  using ConstColumn = Eigen::Map<const Vector>;

  Recorder() { configure(0, 0, 0, 0, 0, 0); }
  Recorder(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny, Eigen::Index nd,
           Eigen::Index capacity) {
    configure(n, m, nz, ny, nd, capacity);
  }

  /// Sizes the storage (allocates) and clears the record; default names.
  void configure(Eigen::Index n, Eigen::Index m, Eigen::Index nz, Eigen::Index ny, Eigen::Index nd,
                 Eigen::Index capacity) {
    if (n < 0 || m < 0 || nz < 0 || ny < 0 || nd < 0 || capacity < 0)
      throw DimensionError("configure", "sizes must be >= 0");
    n_ = n, m_ = m, nz_ = nz, ny_ = ny, nd_ = nd;
    data_.resize(capacity, columns());
    rows_ = 0;
    names_x_ = default_names("x", n);
    names_u_ = default_names("u", m);
    names_z_ = default_names("z", nz);
    names_y_ = default_names("y", ny);
    names_d_ = default_names("d", nd);
  }

  /// Appends one row (no allocation). @throws DimensionError.
  void append(Scalar t, const ConstRef& x, const ConstRef& u, const ConstRef& z, const ConstRef& y,
              const ConstRef& d, Scalar state_cost, Scalar input_cost, bool fallback) {
    if (rows_ >= data_.rows()) throw DimensionError("append", "record capacity exceeded");
    require_size("x", x, n_, 1);
    require_size("u", u, m_, 1);
    require_size("z", z, nz_, 1);
    require_size("y", y, ny_, 1);
    require_size("d", d, nd_, 1);
    Eigen::Index c = 0;
    data_(rows_, c++) = t;
    data_.row(rows_).segment(c, n_) = x.transpose(), c += n_;
    data_.row(rows_).segment(c, m_) = u.transpose(), c += m_;
    data_.row(rows_).segment(c, nz_) = z.transpose(), c += nz_;
    data_.row(rows_).segment(c, ny_) = y.transpose(), c += ny_;
    data_.row(rows_).segment(c, nd_) = d.transpose(), c += nd_;
    data_(rows_, c++) = state_cost;
    data_(rows_, c++) = input_cost;
    data_(rows_, c) = fallback ? Scalar(1) : Scalar(0);
    ++rows_;
  }
  /// Overwrites the control of the last row (the loop records u after the update).
  void set_last_control(const ConstRef& u) {
    require_size("u", u, m_, 1);
    if (rows_ == 0) throw DimensionError("set_last_control", "the record is empty");
    data_.row(rows_ - 1).segment(1 + n_, m_) = u.transpose();
  }
  void set_last_fallback(bool fallback) {
    if (rows_ == 0) throw DimensionError("set_last_fallback", "the record is empty");
    data_(rows_ - 1, columns() - 1) = fallback ? Scalar(1) : Scalar(0);
  }

  Eigen::Index size() const noexcept { return rows_; }
  bool empty() const noexcept { return rows_ == 0; }
  Eigen::Index capacity() const noexcept { return data_.rows(); }
  Eigen::Index state_size() const noexcept { return n_; }
  Eigen::Index input_size() const noexcept { return m_; }
  Eigen::Index disturbance_size() const noexcept { return nz_; }
  Eigen::Index output_size() const noexcept { return ny_; }
  Eigen::Index measured_disturbance_size() const noexcept { return nd_; }

  /// Column views (size() rows). Row k of states() is x(t_k)'.
  ConstColumn time() const { return column(0); }
  ConstBlock states() const { return block(1, n_); }
  ConstBlock inputs() const { return block(1 + n_, m_); }
  ConstBlock disturbances() const { return block(1 + n_ + m_, nz_); }
  ConstBlock outputs() const { return block(1 + n_ + m_ + nz_, ny_); }
  ConstBlock measured_disturbances() const { return block(1 + n_ + m_ + nz_ + ny_, nd_); }
  /// Cumulative J_x(t_k) = int_{t_0}^{t_k} x'Q x dt.
  ConstColumn state_cost() const { return column(columns() - 3); }
  /// Cumulative E_u(t_k).
  ConstColumn input_cost() const { return column(columns() - 2); }
  ConstColumn fallback() const { return column(columns() - 1); }
  /// The whole table (size() x columns()), in CSV column order.
  ConstBlock table() const { return data_.topRows(rows_); }
  Eigen::Index columns() const noexcept { return 1 + n_ + m_ + nz_ + ny_ + nd_ + 3; }

  void set_state_names(const std::vector<std::string>& names) { set_names("names (state)", names, n_, names_x_); }
  void set_input_names(const std::vector<std::string>& names) { set_names("names (input)", names, m_, names_u_); }
  void set_disturbance_names(const std::vector<std::string>& names) {
    set_names("names (disturbance)", names, nz_, names_z_);
  }
  void set_output_names(const std::vector<std::string>& names) { set_names("names (output)", names, ny_, names_y_); }
  void set_measured_disturbance_names(const std::vector<std::string>& names) {
    set_names("names (measured disturbance)", names, nd_, names_d_);
  }
  /// Column names in CSV order.
  std::vector<std::string> column_names() const {
    std::vector<std::string> c{"t"};
    for (const auto* v : {&names_x_, &names_u_, &names_z_, &names_y_, &names_d_})
      c.insert(c.end(), v->begin(), v->end());
    c.insert(c.end(), {"J_x", "E_u", "fallback"});
    return c;
  }

  /// Writes the header and every stride-th row (the last row always).
  /// @throws IoError when the file cannot be opened or written;
  ///         InvalidArgument when stride < 1 or precision < 1.
  void write_csv(const std::string& path, int stride = 1,
                 int precision = std::numeric_limits<Scalar>::max_digits10) const {
    if (stride < 1) throw InvalidArgument("stride", "must be >= 1");
    if (precision < 1) throw InvalidArgument("precision", "must be >= 1");
    std::ofstream out(path);
    if (!out) throw IoError(path, std::strerror(errno));
    const std::vector<std::string> names = column_names();
    for (std::size_t j = 0; j < names.size(); ++j) out << (j ? "," : "") << names[j];
    out << '\n';
    out.precision(precision);
    for (Eigen::Index k = 0; k < rows_; ++k) {
      if (k % stride != 0 && k + 1 != rows_) continue;
      for (Eigen::Index j = 0; j < columns(); ++j) {
        if (j) out << ',';
        out << static_cast<long double>(data_(k, j));
      }
      out << '\n';
    }
    out.flush();
    if (!out) throw IoError(path, "write failed");
  }

 private:
  ConstColumn column(Eigen::Index j) const { return ConstColumn(data_.data() + j * data_.rows(), rows_); }
  ConstBlock block(Eigen::Index col, Eigen::Index count) const { return data_.block(0, col, rows_, count); }

  static std::vector<std::string> default_names(const char* prefix, Eigen::Index count) {
    std::vector<std::string> v;
    for (Eigen::Index i = 0; i < count; ++i) v.push_back(prefix + std::to_string(i + 1));
    return v;
  }
  static void set_names(const char* what, const std::vector<std::string>& names, Eigen::Index count,
                        std::vector<std::string>& target) {
    if (static_cast<Eigen::Index>(names.size()) != count)
      throw DimensionError(what, "must have " + std::to_string(count) + " entries (has " +
                                     std::to_string(names.size()) + ")");
    for (const std::string& s : names)
      if (s.find_first_of(",\"\n\r") != std::string::npos)
        throw InvalidArgument(what, "must not contain commas, quotes or line breaks ('" + s + "')");
    target = names;
  }

  Eigen::Index n_ = 0, m_ = 0, nz_ = 0, ny_ = 0, nd_ = 0;
  Matrix data_;
  Eigen::Index rows_ = 0;
  std::vector<std::string> names_x_, names_u_, names_z_, names_y_, names_d_;
};

}  // namespace simulate
}  // namespace adastab
