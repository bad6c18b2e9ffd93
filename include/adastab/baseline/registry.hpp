// adastab/baseline/registry.hpp -- the registry with every built-in
// controller: the four adaptive ones (control/registry.hpp) and the
// comparators the thesis measures them against (Sec. 5.1-5.4).
//
//   auto reg = adastab::baseline::default_registry<double>();
//   auto c = reg.create("lqg", problem);    // or "ar_lqr_finite", "passive", ...
//
// What each comparator reads from ControlProblem is listed at its
// registration below; docs/baselines.md describes the designs.
#pragma once

#include <memory>
#include <string>

#include "adastab/control/registry.hpp"

namespace adastab {
namespace baseline {

namespace detail {
/// Symmetric square root of a symmetric PSD matrix (negative roundoff
/// eigenvalues clamped to 0): the error weights C1, D12 of the H-infinity
/// generalised plant.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> psd_sqrt(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& M) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> es(M);
  const auto d = es.eigenvalues().cwiseMax(Scalar(0)).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal() * es.eigenvectors().transpose();
}

/// Sizes of the inputs a semi-active scenario feeds (the Lyapunov switching
/// law reads the measured load parameters); comparators accept and ignore them.
template <typename Scalar>
Eigen::Index semi_active_parameter_size(const ControlProblem<Scalar>& p) {
  return p.disturbance_model ? p.disturbance_model->parameter_count() : 0;
}
template <typename Scalar>
void require_semi_active(const ControlProblem<Scalar>& p, const char* name) {
  namespace rg = adastab::detail::registry;
  rg::require_given<Scalar>("A", p.A, name);
  if (p.bilinear.empty())
    throw InvalidArgument("problem.bilinear", std::string("must hold the semi-active matrices B_j for '") + name + "'");
  rg::require_given<Scalar>("u_min", p.u_min, name);
  rg::require_given<Scalar>("u_max", p.u_max, name);
}
}  // namespace detail

/// Adds the comparators of the thesis to a registry.
template <typename Scalar>
void register_baselines(ControllerRegistry<Scalar>& r) {
  using P = ControlProblem<Scalar>;
  using Ptr = std::unique_ptr<AdaptiveController<Scalar>>;
  namespace rg = adastab::detail::registry;
  r.add(
      "lqr",
      // Reads A, B, Q, R, N, h, lqr (options); Bz only for the size of the ignored disturbance input.
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "lqr");
        rg::require_given<Scalar>("B", p.B, "lqr");
        rg::require_sampling(p.h, "lqr");
        auto o = p.lqr;
        if (p.N.size() > 0) o.N = p.N;
        o.disturbance_size = p.Bz.cols();
        if (o.horizon != LqrHorizon::Infinite && o.horizon_steps == 0) o.horizon_steps = p.horizon;
        auto c = std::make_unique<Lqr<Scalar>>(p.A, p.B, p.Q, p.R, p.h, o);
        rg::apply_limits(p, *c);
        return c;
      },
      "LQR of the sampled plant (exact sampled cost, DARE), or finite horizon (Sec. 5.4 comparator)");
  r.add(
      "lqg",
      // Reads A, B, Bz (measured disturbance, a known filter input), C, D, Dz, G, W, V,
      // measurement_delay, Q, R, N, h, lqg (options). The plant and the cost are sampled
      // exactly (zoh, zoh_cost); G, W, V describe the sampled model (Eqs. (5.46)-(5.48)).
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "lqg");
        rg::require_given<Scalar>("B", p.B, "lqg");
        rg::require_given<Scalar>("C", p.C, "lqg");
        rg::require_given<Scalar>("W", p.W, "lqg");
        rg::require_given<Scalar>("V", p.V, "lqg");
        rg::require_sampling(p.h, "lqg");
        const auto Bz = rg::disturbance_input(p);
        const auto plant = discretize::zoh(p.A, p.B, Bz, p.h);
        const auto cost = p.N.size() > 0 ? discretize::zoh_cost(p.A, p.B, p.Q, p.R, p.N, p.h)
                                         : discretize::zoh_cost(p.A, p.B, p.Q, p.R, p.h);
        estimate::KalmanModel<Scalar> m;
        m.Ad = plant.Ad;
        m.Bd = plant.Bd;
        m.Bzd = plant.Bzd;
        m.C = p.C;
        m.D = p.D;
        m.Dz = p.Dz;
        m.G = p.G;
        m.W = p.W;
        m.V = p.V;
        auto o = p.lqg;
        o.kalman.delay = p.measurement_delay ? estimate::MeasurementDelay::OneSample : estimate::MeasurementDelay::None;
        o.lqr.N = cost.Nd;
        auto c = std::make_unique<Lqg<Scalar>>(m, cost.Qd, cost.Rd, o);
        rg::apply_limits(p, *c);
        return c;
      },
      "LQG: steady-state Kalman filter + LQR of the sampled plant (Sec. 5.1-5.2, Alg. 5.1)");
  r.add(
      "hinf",
      // Reads A, B, Bz, C, D, Dz, V (optional), Q, R, h, hinf (options). The generalised plant of
      // Eqs. (5.52)-(5.56): w = [z; v] (disturbance, sensor noise), error e = [Q^1/2 x; R^1/2 u],
      // measurements [y; z] -- the measured disturbance is an extra, noise-free measurement
      // (HinfOptions::regularize_measurements adds the eps-noise it needs). The controller reads
      // y from in.measurement and z from in.disturbance. N is not supported.
      [](const P& p) -> Ptr {
        using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
        rg::require_given<Scalar>("A", p.A, "hinf");
        rg::require_given<Scalar>("B", p.B, "hinf");
        rg::require_given<Scalar>("C", p.C, "hinf");
        rg::require_sampling(p.h, "hinf");
        if (p.N.size() > 0) throw InvalidArgument("problem.N", "is not supported by controller 'hinf' (give N = 0)");
        const auto Bz = rg::disturbance_input(p);
        const Eigen::Index n = p.A.rows(), m = p.B.cols(), nd = Bz.cols(), ny = p.C.rows();
        if (p.Q.rows() != n || p.Q.cols() != n) throw DimensionError("problem.Q", "must be n x n for controller 'hinf'");
        if (p.R.rows() != m || p.R.cols() != m) throw DimensionError("problem.R", "must be m x m for controller 'hinf'");
        GeneralizedPlant<Scalar> g;
        g.A = p.A;
        g.B2 = p.B;
        g.B1 = Matrix::Zero(n, nd + ny);
        g.B1.leftCols(nd) = Bz;
        g.C1 = Matrix::Zero(n + m, n);
        g.C1.topRows(n) = detail::psd_sqrt(p.Q);
        g.D12 = Matrix::Zero(n + m, m);
        g.D12.bottomRows(m) = detail::psd_sqrt(p.R);
        g.D11 = Matrix::Zero(n + m, nd + ny);
        g.C2 = Matrix::Zero(ny + nd, n);
        g.C2.topRows(ny) = p.C;
        g.D21 = Matrix::Zero(ny + nd, nd + ny);
        if (p.Dz.size() > 0) g.D21.topLeftCorner(ny, nd) = p.Dz;
        if (p.V.size() > 0) g.D21.topRightCorner(ny, ny) = detail::psd_sqrt(p.V);
        g.D21.bottomLeftCorner(nd, nd).setIdentity();
        g.D22 = Matrix::Zero(ny + nd, m);
        if (p.D.size() > 0) g.D22.topRows(ny) = p.D;
        const auto design = hinf_synthesis(g, p.hinf);
        auto c = std::make_unique<HinfController<Scalar>>(design, p.h, nd);
        rg::apply_limits(p, *c);
        return c;
      },
      "output-feedback H-infinity regulator (two Riccati equations, gamma bisection), run sampled (Eqs. (5.52)-(5.56))");
  r.add(
      "passive",
      // Reads A, bilinear, Bz, u_min, u_max, u0 (empty: u_max, maximal damping).
      [](const P& p) -> Ptr {
        detail::require_semi_active(p, "passive");
        PassiveOptions<Scalar> o;
        o.parameter_size = detail::semi_active_parameter_size(p);
        const auto u0 = p.u0.size() > 0 ? p.u0 : p.u_max;
        return std::make_unique<Passive<Scalar>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max, u0, o);
      },
      "constant semi-active control u0 (Sec. 5.3, comparative control 1: u0 = 1, maximal damping)");
  r.add(
      "optimal_passive",
      // Reads A, bilinear, Bz, u_min, u_max, Q, optimal_passive (options).
      [](const P& p) -> Ptr {
        detail::require_semi_active(p, "optimal_passive");
        const auto Bz = rg::disturbance_input(p);
        const auto best = optimal_passive(p.A, p.bilinear, Bz, p.u_min, p.u_max, p.Q, p.optimal_passive);
        PassiveOptions<Scalar> o;
        o.parameter_size = detail::semi_active_parameter_size(p);
        return std::make_unique<Passive<Scalar>>(p.A, p.bilinear, Bz, p.u_min, p.u_max, best, o);
      },
      "optimal constant semi-active control, Eqs. (3.88)-(3.96)");
  r.add(
      "clipped_lqr",
      // Reads A, bilinear, Bz, u_min, u_max, Q, R, clipped_lqr (options).
      [](const P& p) -> Ptr {
        detail::require_semi_active(p, "clipped_lqr");
        auto o = p.clipped_lqr;
        o.parameter_size = detail::semi_active_parameter_size(p);
        return std::make_unique<ClippedLqr<Scalar>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max, p.Q,
                                                    p.R, o);
      },
      "clipped-optimal semi-active control (Dyke et al. 1996)");
  r.add(
      "skyhook",
      // Reads A, bilinear, Bz, u_min, u_max, S_abs, S_rel, skyhook (options).
      [](const P& p) -> Ptr {
        detail::require_semi_active(p, "skyhook");
        rg::require_given<Scalar>("S_abs", p.S_abs, "skyhook");
        rg::require_given<Scalar>("S_rel", p.S_rel, "skyhook");
        auto o = p.skyhook;
        o.parameter_size = detail::semi_active_parameter_size(p);
        return std::make_unique<Skyhook<Scalar>>(p.A, p.bilinear, rg::disturbance_input(p), p.u_min, p.u_max, p.S_abs,
                                                 p.S_rel, o);
      },
      "skyhook semi-active damping (Karnopp 1974)");
  r.add(
      "open_loop_optimal",
      // Reads A, bilinear and/or B (affine input), Bz, u_min, u_max, Q, R (optional), x0, h,
      // disturbance_trajectory (n_d x N: the horizon is N h), open_loop_optimal (options).
      [](const P& p) -> Ptr {
        rg::require_given<Scalar>("A", p.A, "open_loop_optimal");
        rg::require_given<Scalar>("x0", p.x0, "open_loop_optimal");
        rg::require_given<Scalar>("disturbance_trajectory", p.disturbance_trajectory, "open_loop_optimal");
        rg::require_sampling(p.h, "open_loop_optimal");
        OpenLoopProblem<Scalar> pb;
        pb.plant.A = p.A;
        pb.plant.B = p.bilinear;
        pb.plant.B_u = p.B.size() > 0 ? p.B : Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(p.A.rows(), 0);
        pb.plant.B_z = rg::disturbance_input(p);
        pb.Q = p.Q;
        pb.R = p.R;
        pb.x0 = p.x0;
        pb.h = p.h;
        pb.intervals = p.disturbance_trajectory.cols();
        pb.disturbance = p.disturbance_trajectory;
        pb.u_lower = p.u_min;
        pb.u_upper = p.u_max;
        const auto res = solve_open_loop_optimal(pb, p.open_loop_optimal);
        return std::make_unique<OpenLoopOptimal<Scalar>>(res.u, p.h, p.A.rows(), 0,
                                                         detail::semi_active_parameter_size(p));
      },
      "open-loop optimal control with the disturbance known in advance (Sec. 5.3, comparative control 2)");
}

/// A registry holding every built-in controller.
template <typename Scalar>
ControllerRegistry<Scalar> default_registry() {
  ControllerRegistry<Scalar> r;
  register_adaptive_controllers(r);
  register_baselines(r);
  return r;
}

}  // namespace baseline
}  // namespace adastab
