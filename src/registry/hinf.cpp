// The registry's "hinf" factory (registry/factories.hpp): the generalised
// plant of Eqs. (5.52)-(5.56) with the measured disturbance as an extra,
// noise-free measurement.
#include <Eigen/Eigenvalues>
#include <memory>

#include "adastab/baseline/hinf.hpp"
#include "factory_support.hpp"

namespace adastab {
namespace registry {

namespace {
/// Symmetric square root of a symmetric PSD matrix (negative roundoff
/// eigenvalues clamped to 0): the error weights C1, D12 of the H-infinity
/// generalised plant.
Eigen::MatrixXd psd_sqrt(const Eigen::MatrixXd& M) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
  const auto d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

ControllerPtr make_hinf(const ControlProblem<double>& p) {
  namespace rg = detail;
  using Matrix = Eigen::MatrixXd;
  rg::require_given("A", p.A, "hinf");
  rg::require_given("B", p.B, "hinf");
  rg::require_given("C", p.C, "hinf");
  rg::require_sampling(p.h, "hinf");
  if (p.N.size() > 0) throw InvalidArgument("problem.N", "is not supported by controller 'hinf' (give N = 0)");
  const auto o = rg::options<baseline::HinfOptions<double>>(p, "hinf", "baseline::HinfOptions<double>");
  const auto Bz = rg::disturbance_input(p);
  const Eigen::Index n = p.A.rows(), m = p.B.cols(), nd = Bz.cols(), ny = p.C.rows();
  if (p.Q.rows() != n || p.Q.cols() != n) throw DimensionError("problem.Q", "must be n x n for controller 'hinf'");
  if (p.R.rows() != m || p.R.cols() != m) throw DimensionError("problem.R", "must be m x m for controller 'hinf'");
  // Without sensor-noise data the plant is the thesis' Sec. 5.2 one, built by
  // the same function a user of baseline/hinf.hpp calls (so a study that
  // constructs it by hand and one that uses the registry get the same design).
  if (p.V.size() == 0 && p.Dz.size() == 0) {
    const auto g = baseline::measured_disturbance_plant<double>(p.A, p.B, Bz, p.C, p.Q, p.R, p.D);
    auto c = std::make_unique<baseline::HinfController<double>>(baseline::hinf_synthesis(g, o), p.h, nd);
    rg::apply_limits(p, *c);
    return c;
  }
  // w = [z; v] (disturbance, sensor noise), e = [Q^1/2 x; R^1/2 u], measurements [y; z].
  baseline::GeneralizedPlant<double> g;
  g.A = p.A;
  g.B2 = p.B;
  g.B1 = Matrix::Zero(n, nd + ny);
  g.B1.leftCols(nd) = Bz;
  g.C1 = Matrix::Zero(n + m, n);
  g.C1.topRows(n) = psd_sqrt(p.Q);
  g.D12 = Matrix::Zero(n + m, m);
  g.D12.bottomRows(m) = psd_sqrt(p.R);
  g.D11 = Matrix::Zero(n + m, nd + ny);
  g.C2 = Matrix::Zero(ny + nd, n);
  g.C2.topRows(ny) = p.C;
  g.D21 = Matrix::Zero(ny + nd, nd + ny);
  if (p.Dz.size() > 0) g.D21.topLeftCorner(ny, nd) = p.Dz;
  if (p.V.size() > 0) g.D21.topRightCorner(ny, ny) = psd_sqrt(p.V);
  g.D21.bottomLeftCorner(nd, nd).setIdentity();
  g.D22 = Matrix::Zero(ny + nd, m);
  if (p.D.size() > 0) g.D22.topRows(ny) = p.D;
  const auto design = baseline::hinf_synthesis(g, o);
  auto c = std::make_unique<baseline::HinfController<double>>(design, p.h, nd);
  rg::apply_limits(p, *c);
  return c;
}

}  // namespace registry
}  // namespace adastab
