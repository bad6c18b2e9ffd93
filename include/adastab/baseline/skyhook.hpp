// adastab/baseline/skyhook.hpp -- skyhook damping (Karnopp, Crosby, Harwood,
// "Vibration control using semi-active force generators", ASME J. Eng. Ind.
// 96(2), 1974): a comparator the thesis names as future work (Chapter 6).
//
// Plant: the bilinear semi-active system of Eq. (3.69) in LyapunovSwitching's
// representation (physical units), x' = A x + sum_j u_j B_j x + B_z z,
// u_j in [u_min_j, u_max_j]. Damper j produces the force c_j(u_j) v_rel,j
// opposing the relative velocity v_rel,j across it; the ideal "skyhook"
// damper would produce c_sky v_abs,j, opposing the absolute velocity v_abs,j
// of the body it is meant to calm. The semi-active device can match the
// skyhook force's direction only when v_abs,j v_rel,j > 0. Both velocities
// are linear in the state, selected by user-given rows:
//     v_abs,j = S_abs.row(j) x,    v_rel,j = S_rel.row(j) x,
// both measured positive in the SAME direction (e.g. upwards; v_rel = velocity
// of the calmed body minus the velocity of the other end of the damper).
//
// Laws (p_j = v_abs,j v_rel,j):
//  * SkyhookMode::OnOff (Karnopp's on/off skyhook):
//        u_j = u_max_j if p_j > 0, else u_min_j;
//  * SkyhookMode::Continuous (clipped continuous skyhook):
//        u_j = clamp(u0_j + g_j v_abs,j / v_rel,j, u_min_j, u_max_j) if p_j > 0, else u_min_j,
//    where the device coefficient is kappa_j (u_j - u0_j) (u0_j = zero-force
//    control, options.zero_force_control, default u_min) and the gain
//    g_j = c_sky,j / kappa_j >= 0 (options.gain) is in control units: the
//    damper then produces the skyhook force c_sky v_abs exactly when it can.
// At p_j = 0 (either velocity zero) the damper is off: u_min_j. Passivity:
// u_j >= u_min_j >= u0_j, the device is always on its dissipative side.
//
// Consistency check: when B_j has rank one, B_j = b_j y_j' (a damper: see
// baseline/clipped_lqr.hpp), the damper's velocity is y_j'x, so S_rel.row(j)
// must be parallel to y_j (either sign): |cos angle| >= 1 - rank_tolerance,
// else NotWellPosedError "S_rel". (B_j of higher rank skips the check.)
//
// Beam of Sec. 5.3: every damper connects the beam at a_j to the ground, so
// its relative velocity is the beam's velocity there,
//     v_rel,j = w_t(a_j) = (2/L) [0, g_j'] x,  g_j = [sin(a_j l pi/L)]_{l=1..n}
// (Eqs. 5.64, 5.72; parallel to y_j of B_j, as the check requires). The
// classical choice v_abs,j = w_t(a_j) makes p_j = w_t(a_j)^2 >= 0: skyhook then
// degenerates to the maximal passive control u = u_max (a ground-mounted
// damper is already a skyhook damper). Meaningful choices hook to another
// point: v_abs,j = w_t(xi_j) at the load or at midspan, (2/L)[0, s(xi_j)'] x
// with s(xi) = [sin(l pi xi/L)]_l; or the displacement-velocity law
// v_abs,j -> w(a_j) = (2/L)[g_j', 0] x, which switches the damper on while the
// support point moves away from its rest position (w w_t > 0). Say which.
//
// Preconditions (constructor; each failure names the argument): the plant as
// for Passive; S_abs, S_rel m x n, finite, with non-zero rows (DimensionError /
// InvalidArgument); S_rel consistent with rank-one B_j (NotWellPosedError
// "S_rel"); Continuous: gain of size m, finite, >= 0 (InvalidArgument
// "options.gain"); zero_force_control empty or size m, finite, <= u_min;
// rank_tolerance finite >= 0; parameter/disturbance sizes >= 0.
// Run time: no allocation in update(); fallback_control() = u_min.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "adastab/baseline/passive.hpp"
#include "adastab/control/adaptive_controller.hpp"
#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"

namespace adastab {
namespace baseline {

enum class SkyhookMode {
  OnOff,       ///< u_max when v_abs v_rel > 0, else u_min
  Continuous,  ///< clipped continuous skyhook (needs options.gain)
};

template <typename Scalar>
struct SkyhookOptions {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  SkyhookMode mode = SkyhookMode::OnOff;
  /// Continuous: g_j = c_sky,j / kappa_j (control units), size m, >= 0.
  Vector gain;
  /// Control at which damper j produces no force (physical units), <= u_min; empty: u_min.
  Vector zero_force_control;
  /// Tolerance of the S_rel / B_j consistency check (and of the rank-one test of B_j).
  Scalar rank_tolerance = std::sqrt(std::numeric_limits<Scalar>::epsilon());
  /// Disturbance parameters / samples accepted and ignored.
  Eigen::Index parameter_size = 0;
  Eigen::Index disturbance_size = 0;
};

/// Skyhook semi-active damping.
template <typename Scalar>
class Skyhook final : public AdaptiveController<Scalar> {
  using Base = AdaptiveController<Scalar>;

 public:
  using typename Base::Input;
  using typename Base::Matrix;
  using typename Base::Vector;
  using Options = SkyhookOptions<Scalar>;

  /// @param S_abs m x n rows selecting the absolute velocity to be hooked to the sky
  /// @param S_rel m x n rows selecting each damper's relative velocity (same sign convention)
  Skyhook(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z, const Vector& u_min,
          const Vector& u_max, const Matrix& S_abs, const Matrix& S_rel, const Options& options = Options());

  const char* name() const noexcept override;
  SkyhookMode mode() const noexcept { return opt_.mode; }
  /// v_abs and v_rel of the last update.
  const Vector& absolute_velocity() const noexcept { return va_; }
  const Vector& relative_velocity() const noexcept { return vr_; }
  const Vector& zero_force_control() const noexcept { return u0_; }

 protected:
  void compute_control(const Input& in, Eigen::Ref<Vector> u) override;
  void fallback_control(const Input&, Eigen::Ref<Vector> u) override;
  void do_reset() override;

 private:
  static Eigen::Index validated_n(const Matrix& A, const std::vector<Matrix>& B, const Matrix& B_z,
                                  const Vector& u_min, const Vector& u_max, const Matrix& S_abs,
                                  const Matrix& S_rel, const Options& o);

  void check_rel_row(const Matrix& Bj, Eigen::Index j) const;

  Options opt_;
  Vector u_min_, u_max_, u0_, gain_, va_, vr_;
  Matrix S_abs_, S_rel_;
};

}  // namespace baseline
}  // namespace adastab

#include "adastab/baseline/skyhook_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace baseline {
extern template class Skyhook<double>;
}  // namespace baseline
}  // namespace adastab
