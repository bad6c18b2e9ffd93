// adastab/registry/factories.hpp -- the built-in factories of the registry
// (registry.hpp) as plain functions, compiled in the library for double (one
// source file each under src/registry/). default_registry() maps the names to
// these; call one directly to design one controller without building the map,
// or to register a built-in design in a registry over your own problem type:
//   ControllerRegistry<double, MyProblem> r;
//   r.add("lqg", [](const MyProblem& q) { return adastab::registry::make_lqg(q.control); });
//
// Each reads the ControlProblem fields listed at it (and nothing else), takes
// its option block from problem.options under its name (registry.hpp: the
// names, the option types, the fields set from the problem), and throws
// InvalidArgument naming a missing or invalid field ("problem.B", ...), or
// what its design throws (DimensionError, NotWellPosedError, NumericalError).
// "Limits" below: u_min and u_max, when given (both), become the saturation
// of an active design.
#pragma once

#include <memory>

#include "adastab/control/adaptive_controller.hpp"
#include "adastab/registry/registry.hpp"

namespace adastab {
namespace registry {

using ControllerPtr = std::unique_ptr<AdaptiveController<double>>;

// --- the adaptive controllers (Chapters 3-4) ---

/// control::ArLqrFinite, finite-horizon LQR with AR disturbance identification
/// (Sec. 3.2, Alg. 3.3). Reads A, B, Bz, h, Q, R, horizon (i_T), limits.
ControllerPtr make_ar_lqr_finite(const ControlProblem<double>& problem);

/// control::ArLqrInfinite, infinite-horizon alpha-shift LQR with AR disturbance
/// identification (Sec. 3.3, Alg. 3.4). Reads A, B, Bz, h, Q, R, limits.
ControllerPtr make_ar_lqr_infinite(const ControlProblem<double>& problem);

/// LyapunovSwitching, semi-active switching with a parametric disturbance
/// model (Sec. 3.4, Alg. 3.5). Reads A, bilinear, Bz (empty: no disturbance
/// input), u_min, u_max, Q, u0, disturbance_model (optional).
ControllerPtr make_lyapunov_switching(const ControlProblem<double>& problem);

/// PolicyIteration, continuous-time policy iteration from measured costs
/// (Sec. 4.1, Alg. 4.1). Reads B, Q, R, K0, limits.
ControllerPtr make_policy_iteration(const ControlProblem<double>& problem);

// --- the comparators (Sec. 5.1-5.4) ---

/// baseline::Lqr of the sampled plant (exact sampled cost, DARE), or finite
/// horizon (Sec. 5.4 comparator). Reads A, B, Q, R, N, h, horizon (finite
/// horizons with horizon_steps 0), limits; Bz only for the size of the
/// ignored disturbance input.
ControllerPtr make_lqr(const ControlProblem<double>& problem);

/// baseline::Lqg, steady-state Kalman filter + LQR of the sampled plant
/// (Sec. 5.1-5.2, Alg. 5.1). Reads A, B, Bz (measured disturbance, a known
/// filter input; empty: none), C, D, Dz, G, W, V, measurement_delay, Q, R, N,
/// h, limits. The plant and the cost are sampled exactly (zoh, zoh_cost);
/// G, W, V describe the sampled model (Eqs. (5.46)-(5.48)).
ControllerPtr make_lqg(const ControlProblem<double>& problem);

/// baseline::HinfController, output-feedback H-infinity regulator (two
/// Riccati equations, gamma bisection), run sampled (Eqs. (5.52)-(5.56)).
/// Reads A, B, Bz, C, D, Dz, V (optional), Q, R, h, limits. The generalised
/// plant: w = [z; v] (disturbance, sensor noise), error e = [Q^1/2 x; R^1/2 u],
/// measurements [y; z] -- the measured disturbance is an extra, noise-free
/// measurement (HinfOptions::regularize_measurements adds the eps-noise it
/// needs). The controller reads y from in.measurement and z from
/// in.disturbance. N is not supported (InvalidArgument("problem.N")).
/// With V and Dz not given, the generalised plant is exactly
/// baseline::measured_disturbance_plant(A, B, Bz, C, Q, R, D) (no noise
/// channels beyond the regularisation), the design of the building study.
ControllerPtr make_hinf(const ControlProblem<double>& problem);

/// baseline::Passive, constant semi-active control u0 (Sec. 5.3, comparative
/// control 1). Reads A, bilinear, Bz, u_min, u_max, u0 (empty: u_max, maximal
/// damping).
ControllerPtr make_passive(const ControlProblem<double>& problem);

/// baseline::Passive at the optimum of baseline::optimal_passive(), the optimal
/// constant semi-active control (Eqs. (3.88)-(3.96)). Reads A, bilinear, Bz,
/// u_min, u_max, Q. (Uses NLopt through adastab::optimize.)
ControllerPtr make_optimal_passive(const ControlProblem<double>& problem);

/// baseline::ClippedLqr, clipped-optimal semi-active control (Dyke et al.
/// 1996). Reads A, bilinear, Bz, u_min, u_max, Q, R.
ControllerPtr make_clipped_lqr(const ControlProblem<double>& problem);

/// baseline::Skyhook, skyhook semi-active damping (Karnopp 1974). Reads A,
/// bilinear, Bz, u_min, u_max, S_abs, S_rel.
ControllerPtr make_skyhook(const ControlProblem<double>& problem);

/// baseline::OpenLoopOptimal replaying the solution of
/// baseline::solve_open_loop_optimal(), open-loop optimal control with the
/// disturbance known in advance (Sec. 5.3, comparative control 2). Reads A,
/// bilinear and/or B (affine input), Bz, u_min, u_max, Q, R (optional), x0, h,
/// disturbance_trajectory (n_d x N: the horizon is N h). (NLopt, as above.)
ControllerPtr make_open_loop_optimal(const ControlProblem<double>& problem);

}  // namespace registry
}  // namespace adastab
