#pragma once
// adastab/identify/shear_building_fit_impl.hpp -- the bodies of the shear-building fits
// (thesis Appendix A, Eqs. (A.1)-(A.5)) and their Levenberg-Marquardt functors (see
// shear_building_fit.hpp).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <string>
#include <unsupported/Eigen/NonLinearOptimization>
#include <vector>

#include "adastab/core/checks.hpp"
#include "adastab/core/error.hpp"
#include "adastab/identify/shear_building_fit.hpp"

namespace adastab {
namespace identify {

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> storey_chain_matrix(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& p) {
  if (p.size() < 1) throw DimensionError("storey values", "must have at least one entry");
  require_finite("storey values", p);
  const Eigen::Index n = p.size();
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> K =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    K(j, j) += p(j);
    if (j > 0) {
      K(j - 1, j - 1) += p(j);
      K(j - 1, j) -= p(j);
      K(j, j - 1) -= p(j);
    }
  }
  return K;
}

namespace shear_detail {

/// Runs MINPACK lmder with an explicit iteration cap.
template <typename Functor, typename Scalar>
LevenbergMarquardtReport run_lm(Functor& f, Vec<Scalar>& x, int max_iterations, Scalar tolerance) {
  Eigen::LevenbergMarquardt<Functor, Scalar> lm(f);
  lm.parameters.ftol = tolerance;
  lm.parameters.xtol = tolerance;
  lm.parameters.maxfev = 10 * max_iterations + 10;
  LevenbergMarquardtReport rep;
  Vec<Scalar> r(f.values());
  f(x, r);
  rep.initial_cost = double(r.norm());
  int status = lm.minimizeInit(x);
  int it = 0;
  if (status != Eigen::LevenbergMarquardtSpace::ImproperInputParameters) {
    do {
      status = lm.minimizeOneStep(x);
      ++it;
    } while (status == Eigen::LevenbergMarquardtSpace::Running && it < max_iterations);
    if (status == Eigen::LevenbergMarquardtSpace::Running) status = -3;
  }
  f(x, r);
  rep.final_cost = double(r.norm());
  rep.status = status;
  rep.status_text = lm_status_text(status);
  rep.converged = (status >= 1 && status <= 4) || (status >= 6 && status <= 8);
  rep.iterations = it;
  rep.function_evaluations = int(lm.nfev);
  return rep;
}

/// Storey difference vector s_j = e_j - e_{j-1} applied: (M s_j) column j of M minus column j-1.
template <typename Derived>
auto storey_diff_col(const Eigen::MatrixBase<Derived>& H, Eigen::Index j) {
  return (j > 0 ? (H.col(j) - H.col(j - 1)).eval() : H.col(j).eval());
}

template <typename Scalar>
struct StaticFunctor {
  const Mat<Scalar>* X;
  Scalar f, scale;
  Eigen::Index n;
  Eigen::Index values() const { return n * n; }
  Eigen::Index inputs() const { return n; }
  Mat<Scalar> flexibility(const Vec<Scalar>& theta) const {
    const Vec<Scalar> k = theta.array().exp().matrix();
    // (K^-1)_il = sum_{j <= min(i,l)} 1/k_j: exact, no factorisation needed.
    Vec<Scalar> cum(n);
    Scalar s = Scalar(0);
    for (Eigen::Index j = 0; j < n; ++j) cum(j) = (s += Scalar(1) / k(j));
    Mat<Scalar> F(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index l = 0; l < n; ++l) F(i, l) = cum(std::min(i, l));
    return F;
  }
  int operator()(const Vec<Scalar>& theta, Vec<Scalar>& r) const {
    const Mat<Scalar> F = flexibility(theta);
    Eigen::Map<Mat<Scalar>>(r.data(), n, n) = (*X - f * F) / scale;
    return 0;
  }
  int df(const Vec<Scalar>& theta, Mat<Scalar>& J) const {
    const Mat<Scalar> F = flexibility(theta);
    for (Eigen::Index j = 0; j < n; ++j) {
      const Vec<Scalar> g = storey_diff_col(F, j);  // K^-1 s_j
      const Scalar kj = std::exp(theta(j));
      // dr/dlog k_j = + f k_j (K^-1 s_j)(K^-1 s_j)' / scale
      Mat<Scalar> d = (f * kj / scale) * (g * g.transpose());
      J.col(j) = Eigen::Map<Vec<Scalar>>(d.data(), n * n);
    }
    return 0;
  }
};

template <typename Scalar>
struct HarmonicFunctor {
  using Cplx = std::complex<Scalar>;
  using CMat = Eigen::Matrix<Cplx, Eigen::Dynamic, Eigen::Dynamic>;
  const Mat<Scalar>* K;
  const Vec<Scalar>* omega;
  const std::vector<Mat<Scalar>>* amp;
  Vec<Scalar> weight;  // per source
  Vec<Scalar> m0;      // mass map centre: m = m0 exp(g(theta_m))
  Scalar L = Scalar(0);  // g = L tanh(theta / L) (masses within m0 e^{+-L}); 0: g = theta
  Eigen::Index n;
  Vec<Scalar> masses(const Vec<Scalar>& theta) const {
    Vec<Scalar> m(n);
    for (Eigen::Index j = 0; j < n; ++j)
      m(j) = m0(j) * std::exp(L > Scalar(0) ? L * std::tanh(theta(j) / L) : theta(j));
    return m;
  }
  Vec<Scalar> mass_slope(const Vec<Scalar>& theta, const Vec<Scalar>& m) const {  // dm/dtheta
    Vec<Scalar> d(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const Scalar th = L > Scalar(0) ? std::tanh(theta(j) / L) : Scalar(0);
      d(j) = m(j) * (Scalar(1) - th * th);
    }
    return d;
  }
  // Residual entries per frequency: the force block G(:, 0:n) = H is complex
  // symmetric (reciprocity), so the pair (i, k), (k, i) is one residual with
  // weight sqrt(s_k^2 + s_i^2) and the weighted mean of the two data values
  // (the same objective as (A.5) up to a constant); then the base column.
  struct Entry {
    Eigen::Index i, k;  // row, source
    Scalar w;           // weight
    Scalar wi, wk;      // data weights: target = wk A(i,k) + wi A(k,i)
  };
  std::vector<Entry> entries;
  void build_entries() {
    entries.clear();
    for (Eigen::Index k = 0; k < n; ++k)
      for (Eigen::Index i = 0; i <= k; ++i) {
        if (i == k) {
          entries.push_back({i, k, weight(k), Scalar(0), Scalar(1)});
        } else {
          const Scalar a = weight(k) * weight(k), b = weight(i) * weight(i);
          entries.push_back({i, k, std::sqrt(a + b), b / (a + b), a / (a + b)});
        }
      }
    for (Eigen::Index i = 0; i < n; ++i) entries.push_back({i, n, weight(n), Scalar(0), Scalar(1)});
  }
  Scalar prior = Scalar(0);  // mu: extra residuals mu theta_m,j (a weak pull towards m0)
  Eigen::Index values() const { return omega->size() * Eigen::Index(entries.size()) + (prior > Scalar(0) ? n : 0); }
  Eigen::Index inputs() const { return 2 * n; }

  // G = Z^-1 [I, M 1] and H = Z^-1.
  void response(const Vec<Scalar>& m, const Vec<Scalar>& c, Scalar w, CMat& H, CMat& G) const {
    const Mat<Scalar> C = storey_chain_matrix<Scalar>(c);
    CMat Z = (*K).template cast<Cplx>();
    Z.diagonal() -= (w * w * m).template cast<Cplx>();
    Z += Cplx(Scalar(0), w) * C.template cast<Cplx>();
    H = Z.partialPivLu().inverse();
    G.resize(n, n + 1);
    G.leftCols(n) = H;
    G.col(n) = H * m.template cast<Cplx>();
  }
  Scalar target(const Mat<Scalar>& A, const Entry& e) const {
    return e.k < n && e.i != e.k ? e.wk * A(e.i, e.k) + e.wi * A(e.k, e.i) : A(e.i, e.k);
  }
  int operator()(const Vec<Scalar>& theta, Vec<Scalar>& r) const {
    const Vec<Scalar> m = masses(theta), c = theta.tail(n).array().exp().matrix();
    CMat H, G;
    Eigen::Index p = 0;
    for (Eigen::Index q = 0; q < omega->size(); ++q) {
      response(m, c, (*omega)(q), H, G);
      const Mat<Scalar>& A = (*amp)[std::size_t(q)];
      for (const Entry& e : entries) r(p++) = e.w * (std::abs(G(e.i, e.k)) - target(A, e));
    }
    if (prior > Scalar(0))
      for (Eigen::Index j = 0; j < n; ++j) r(p++) = prior * theta(j);
    return 0;
  }
  int df(const Vec<Scalar>& theta, Mat<Scalar>& J) const {
    const Vec<Scalar> m = masses(theta), c = theta.tail(n).array().exp().matrix();
    const Vec<Scalar> dm = mass_slope(theta, m);
    CMat H, G;
    Eigen::Index p0 = 0;
    const Eigen::Index block = Eigen::Index(entries.size());
    for (Eigen::Index q = 0; q < omega->size(); ++q) {
      const Scalar w = (*omega)(q);
      response(m, c, w, H, G);
      // d|g_ik| = Re(conj(g) dg) / |g|, with
      //   masses:  dG = H e_j (w^2 G_j. + e_{n+1}'),  dampers: dG = -j w (H s_j)(s_j' G)
      for (Eigen::Index j = 0; j < n; ++j) {
        const auto hj = H.col(j);
        const Eigen::Matrix<Cplx, Eigen::Dynamic, 1> Hs = storey_diff_col(H, j);
        const Eigen::Matrix<Cplx, 1, Eigen::Dynamic> sG =
            (j > 0 ? (G.row(j) - G.row(j - 1)).eval() : G.row(j).eval());
        for (std::size_t t = 0; t < entries.size(); ++t) {
          const Entry& e = entries[t];
          const Eigen::Index row = p0 + Eigen::Index(t);
          const Cplx gik = G(e.i, e.k);
          const Scalar a = std::abs(gik);
          if (!(a > Scalar(0))) {
            J(row, j) = J(row, n + j) = Scalar(0);
            continue;
          }
          const Cplx rowm = w * w * G(j, e.k) + (e.k == n ? Cplx(1) : Cplx(0));
          const Cplx rowc = Cplx(Scalar(0), -w) * sG(e.k);
          const Cplx g = std::conj(gik);
          J(row, j) = e.w * dm(j) * std::real(g * hj(e.i) * rowm) / a;
          J(row, n + j) = e.w * c(j) * std::real(g * Hs(e.i) * rowc) / a;
        }
      }
      p0 += block;
    }
    if (prior > Scalar(0)) {
      J.bottomRows(n).setZero();
      for (Eigen::Index j = 0; j < n; ++j) J(p0 + j, j) = prior;
    }
    return 0;
  }
};

template <typename Scalar>
StaticFitResult<Scalar> fit_storey_stiffnesses(const Eigen::Ref<const Mat<Scalar>>& X_meas, Scalar f_static,
                                               const StaticFitOptions& options) {
  using Vector = Vec<Scalar>;
  using Matrix = Mat<Scalar>;
  require_square("X_meas", X_meas);
  if (X_meas.rows() < 1) throw DimensionError("X_meas", "must not be empty");
  require_finite("X_meas", X_meas);
  if (!(std::isfinite(double(f_static)) && f_static > Scalar(0)))
    throw InvalidArgument("f_static", "must be finite and > 0");
  if (options.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");
  if (!(options.tolerance > 0)) throw InvalidArgument("options.tolerance", "must be > 0");
  const Eigen::Index n = X_meas.rows();
  const Matrix X = X_meas;
  const Scalar scale = X.norm();
  if (!(scale > Scalar(0))) throw InvalidArgument("X_meas", "must not be zero");
  // Linear LS in the compliances: X_il / f = sum_{j <= min(i,l)} phi_j.
  Matrix D = Matrix::Zero(n * n, n);
  Vector b(n * n);
  for (Eigen::Index l = 0; l < n; ++l)
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index row = l * n + i;
      for (Eigen::Index j = 0; j <= std::min(i, l); ++j) D(row, j) = Scalar(1);
      b(row) = X(i, l) / f_static;
    }
  StaticFitResult<Scalar> res;
  res.linear_compliance = D.colPivHouseholderQr().solve(b);
  const Scalar mean_abs = res.linear_compliance.cwiseAbs().mean();
  Vector theta(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Scalar phi = std::max(res.linear_compliance(j), Scalar(1e-3) * mean_abs);
    theta(j) = -std::log(phi);
  }
  StaticFunctor<Scalar> fun{&X, f_static, scale, n};
  res.report = run_lm(fun, theta, options.max_iterations, Scalar(options.tolerance));
  res.stiffness = theta.array().exp().matrix();
  res.relative_residual = Scalar(res.report.final_cost);
  return res;
}

}  // namespace shear_detail

template <typename Scalar>
Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, Eigen::Dynamic> shear_building_frf(
    const ShearBuildingParameters<Scalar>& p, Scalar omega) {
  const Eigen::Index n = p.stiffness.size();
  if (n < 1) throw DimensionError("parameters.stiffness", "must have at least one entry");
  require_size("parameters.mass", p.mass, n, 1);
  require_size("parameters.damping", p.damping, n, 1);
  require_finite("parameters.mass", p.mass);
  if (!(std::isfinite(double(omega)) && omega >= Scalar(0))) throw InvalidArgument("omega", "must be finite and >= 0");
  shear_detail::HarmonicFunctor<Scalar> f;
  const auto K = storey_chain_matrix<Scalar>(p.stiffness);
  f.K = &K;
  f.n = n;
  typename shear_detail::HarmonicFunctor<Scalar>::CMat H, G;
  f.response(p.mass, p.damping, omega, H, G);
  return G;
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> uniform_frequencies(Scalar f_max_hz, Eigen::Index n_freq) {
  if (!(std::isfinite(double(f_max_hz)) && f_max_hz > Scalar(0))) throw InvalidArgument("f_max_hz", "must be finite and > 0");
  if (n_freq < 1) throw InvalidArgument("n_freq", "must be >= 1");
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> f(n_freq);
  for (Eigen::Index q = 0; q < n_freq; ++q) f(q) = f_max_hz * Scalar(q + 1) / Scalar(n_freq);
  return f;
}

template <typename Scalar>
HarmonicResponseData<Scalar> shear_building_amplitudes(const ShearBuildingParameters<Scalar>& p,
                                                       const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& f_hz) {
  HarmonicResponseData<Scalar> d;
  d.frequency_hz = f_hz;
  for (Eigen::Index q = 0; q < f_hz.size(); ++q)
    d.amplitude.push_back(shear_building_frf(p, Scalar(2 * 3.14159265358979323846) * f_hz(q)).cwiseAbs());
  return d;
}

template <typename Scalar>
HarmonicFitResult<Scalar> fit_masses_and_damping(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& stiffness,
                                                 const HarmonicResponseData<Scalar>& data,
                                                 const HarmonicFitOptions& options) {
  using Vector = shear_detail::Vec<Scalar>;
  using Matrix = shear_detail::Mat<Scalar>;
  const Eigen::Index n = stiffness.size();
  if (n < 1) throw DimensionError("stiffness", "must have at least one entry");
  require_finite("stiffness", stiffness);
  if ((stiffness.array() <= Scalar(0)).any()) throw InvalidArgument("stiffness", "must be > 0");
  const Eigen::Index nw = data.frequency_hz.size();
  if (nw < 1) throw InvalidArgument("data.frequency_hz", "must list at least one frequency");
  if (std::size_t(nw) != data.amplitude.size())
    throw DimensionError("data.amplitude", "must hold one matrix per frequency");
  require_finite("data.frequency_hz", data.frequency_hz);
  if ((data.frequency_hz.array() <= Scalar(0)).any()) throw InvalidArgument("data.frequency_hz", "must be > 0");
  for (const Matrix& A : data.amplitude) {
    require_size("data.amplitude[q]", A, n, n + 1);
    require_finite("data.amplitude[q]", A);
    if ((A.array() < Scalar(0)).any()) throw InvalidArgument("data.amplitude[q]", "must be >= 0");
  }
  if (options.max_iterations < 1) throw InvalidArgument("options.max_iterations", "must be >= 1");
  if (!(options.tolerance > 0)) throw InvalidArgument("options.tolerance", "must be > 0");
  if (!(options.initial_damping_ratio > 0)) throw InvalidArgument("options.initial_damping_ratio", "must be > 0");
  if (!(std::isfinite(options.mass_prior_weight) && options.mass_prior_weight >= 0))
    throw InvalidArgument("options.mass_prior_weight", "must be finite and >= 0");
  if (!(options.mass_bound_ratio == 0 || (std::isfinite(options.mass_bound_ratio) && options.mass_bound_ratio > 1)))
    throw InvalidArgument("options.mass_bound_ratio", "must be 0 (unbounded) or finite and > 1");
  auto check_init = [n](const char* name, const Eigen::VectorXd& v) {
    if (v.size() == 0) return;
    require_size(name, v, n, 1);
    require_finite(name, v);
    if ((v.array() <= 0.0).any()) throw InvalidArgument(name, "must be > 0");
  };
  check_init("options.initial_mass", options.initial_mass);
  check_init("options.initial_damping", options.initial_damping);

  const Matrix K = storey_chain_matrix<Scalar>(stiffness);
  Vector omega = Scalar(2 * 3.14159265358979323846) * data.frequency_hz;
  // per-source weights
  Vector weight = Vector::Ones(n + 1);
  if (options.weighting == HarmonicWeighting::PerSourcePeak) {
    for (Eigen::Index k = 0; k <= n; ++k) {
      Scalar mx = Scalar(0);
      for (const Matrix& A : data.amplitude) mx = std::max(mx, A.col(k).maxCoeff());
      if (!(mx > Scalar(0)))
        throw InvalidArgument("data.amplitude", "source " + std::to_string(k + 1) +
                                                    " has no non-zero amplitude (PerSourcePeak weighting)");
      weight(k) = Scalar(1) / mx;
    }
  }
  // initial point
  HarmonicFitResult<Scalar> res;
  res.initial.stiffness = stiffness;
  if (options.initial_mass.size() == n) {
    res.initial.mass = options.initial_mass.template cast<Scalar>();
  } else {
    Eigen::Index q0;
    data.frequency_hz.minCoeff(&q0);
    Vector m0 = K * data.amplitude[std::size_t(q0)].col(n);
    const Scalar total = m0.sum();
    if (!(total > Scalar(0)))
      throw InvalidArgument("data.amplitude", "the lowest-frequency base response gives no positive mass estimate; "
                                              "give options.initial_mass");
    if (options.initial_mass_rule == InitialMass::Uniform) {
      m0.setConstant(total / Scalar(n));
    } else {
      const Scalar mean = total / Scalar(n);
      for (Eigen::Index j = 0; j < n; ++j) m0(j) = std::max(m0(j), Scalar(1e-3) * mean);
    }
    res.initial.mass = m0;
  }
  if (options.initial_damping.size() == n) {
    res.initial.damping = options.initial_damping.template cast<Scalar>();
  } else {
    const Vector minv_sqrt = res.initial.mass.cwiseSqrt().cwiseInverse();
    const Matrix Kt = minv_sqrt.asDiagonal() * K * minv_sqrt.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Matrix> es(Kt, Eigen::EigenvaluesOnly);
    const Scalar w1 = std::sqrt(std::max(es.eigenvalues()(0), Scalar(0)));
    const Scalar beta = w1 > Scalar(0) ? Scalar(2 * options.initial_damping_ratio) / w1 : Scalar(1e-3);
    res.initial.damping = beta * stiffness;
  }
  Vector theta(2 * n);
  theta.head(n).setZero();  // m = m0 exp(g(0)) = m0
  theta.tail(n) = res.initial.damping.array().log().matrix();

  shear_detail::HarmonicFunctor<Scalar> fun;
  fun.K = &K;
  fun.omega = &omega;
  fun.amp = &data.amplitude;
  fun.weight = weight;
  fun.m0 = res.initial.mass;
  fun.L = options.mass_bound_ratio > 0 ? Scalar(std::log(options.mass_bound_ratio)) : Scalar(0);
  fun.n = n;
  fun.build_entries();
  {
    Scalar ref2 = Scalar(0);
    for (const Matrix& A : data.amplitude) ref2 += (A * weight.asDiagonal()).squaredNorm();
    fun.prior = Scalar(options.mass_prior_weight) * std::sqrt(ref2 / Scalar(n));
  }
  res.report = shear_detail::run_lm(fun, theta, options.max_iterations, Scalar(options.tolerance));
  res.parameters.stiffness = stiffness;
  res.parameters.mass = fun.masses(theta);
  res.parameters.damping = theta.tail(n).array().exp().matrix();
  res.source_weight = weight;
  Scalar ref = Scalar(0);
  for (const Matrix& A : data.amplitude) ref += (A * weight.asDiagonal()).squaredNorm();
  res.relative_residual = Scalar(res.report.final_cost) / std::sqrt(ref);
  return res;
}

}  // namespace identify
}  // namespace adastab
