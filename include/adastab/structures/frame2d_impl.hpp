#pragma once
// The bodies of Frame2d and RayleighCoefficients (frame2d.hpp): assembly of the plane frame (thesis Sec. 5.2).
#include <cmath>
#include <utility>

#include "adastab/structures/frame2d.hpp"

namespace adastab {
namespace structures {

// ---- RayleighCoefficients -----------------------------------------------------

template <typename Scalar>
auto RayleighCoefficients<Scalar>::from_damping_ratio(Scalar zeta, Scalar f1_hz, Scalar f2_hz)
    -> RayleighCoefficients {
  check(zeta, f1_hz, f2_hz);
  const Scalar pi = Scalar(3.14159265358979323846264338327950288L);
  const Scalar w1 = Scalar(2) * pi * f1_hz, w2 = Scalar(2) * pi * f2_hz;
  return {Scalar(2) * zeta * w1 * w2 / (w1 + w2), Scalar(2) * zeta / (w1 + w2)};
}

template <typename Scalar>
auto RayleighCoefficients<Scalar>::from_damping_ratio_hz_as_rad(Scalar zeta, Scalar f1_hz, Scalar f2_hz)
    -> RayleighCoefficients {
  check(zeta, f1_hz, f2_hz);
  return {Scalar(2) * zeta * f1_hz * f2_hz / (f1_hz + f2_hz), Scalar(2) * zeta / (f1_hz + f2_hz)};
}

template <typename Scalar>
Scalar RayleighCoefficients<Scalar>::damping_ratio_at(Scalar f_hz) const {
  const Scalar w = Scalar(2) * Scalar(3.14159265358979323846264338327950288L) * f_hz;
  return alpha / (Scalar(2) * w) + beta * w / Scalar(2);
}

template <typename Scalar>
void RayleighCoefficients<Scalar>::check(Scalar zeta, Scalar f1, Scalar f2) {
  if (!(std::isfinite(zeta) && zeta >= Scalar(0)))
    throw InvalidArgument("zeta", "must be finite and >= 0");
  if (!(std::isfinite(f1) && f1 > Scalar(0))) throw InvalidArgument("f1_hz", "must be finite and > 0");
  if (!(std::isfinite(f2) && f2 > Scalar(0))) throw InvalidArgument("f2_hz", "must be finite and > 0");
}

// ---- Frame2d: building ----------------------------------------------------------

template <typename Scalar>
Frame2d<Scalar>::Frame2d(FrameOptions options) : options_(options) {
  if (options_.elements_per_member < 1)
    throw InvalidArgument("options.elements_per_member", "must be >= 1");
}

template <typename Scalar>
auto Frame2d<Scalar>::add_node(Scalar x, Scalar y) -> Index {
  if (!(std::isfinite(x) && std::isfinite(y))) throw InvalidArgument("x, y", "must be finite");
  touch();
  nodes_.push_back({x, y});
  restrained_.insert(restrained_.end(), {false, false, false});
  nodal_mass_.insert(nodal_mass_.end(), {Scalar(0), Scalar(0), Scalar(0)});
  return static_cast<Index>(nodes_.size()) - 1;
}

template <typename Scalar>
auto Frame2d<Scalar>::add_member(Index node1, Index node2, const BeamSection<Scalar>& section, std::string label)
    -> Index {
  return add_member(node1, node2, section, options_.elements_per_member, std::move(label));
}

template <typename Scalar>
auto Frame2d<Scalar>::add_member(Index node1, Index node2, const BeamSection<Scalar>& section, int n_sub,
                                 std::string label) -> Index {
  check_node("node1", node1);
  check_node("node2", node2);
  if (node1 == node2) throw InvalidArgument("node2", "must differ from node1");
  if (n_sub < 1) throw InvalidArgument("n_sub", "must be >= 1");
  detail::check_section(section);
  const Node a = nodes_[static_cast<std::size_t>(node1)], b = nodes_[static_cast<std::size_t>(node2)];
  detail::check_length(Scalar(std::hypot(b.x - a.x, b.y - a.y)));
  touch();
  Member m{node1, node2, section, {}, static_cast<Index>(elements_.size()), n_sub, std::move(label)};
  m.nodes.push_back(node1);
  for (int k = 1; k < n_sub; ++k) {
    const Scalar t = Scalar(k) / Scalar(n_sub);
    m.nodes.push_back(add_node(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)));
  }
  m.nodes.push_back(node2);
  const Index id = static_cast<Index>(members_.size());
  for (int k = 0; k < n_sub; ++k)
    elements_.push_back({m.nodes[static_cast<std::size_t>(k)], m.nodes[static_cast<std::size_t>(k) + 1], id});
  members_.push_back(std::move(m));
  return id;
}

template <typename Scalar>
void Frame2d<Scalar>::restrain(Index node, Dof dof) {
  check_node("node", node);
  touch();
  restrained_[slot(node, dof)] = true;
}

template <typename Scalar>
void Frame2d<Scalar>::restrain_all(Index node) {
  restrain(node, Dof::Ux);
  restrain(node, Dof::Uy);
  restrain(node, Dof::Rz);
}

template <typename Scalar>
bool Frame2d<Scalar>::is_restrained(Index node, Dof dof) const {
  check_node("node", node);
  return restrained_[slot(node, dof)];
}

template <typename Scalar>
void Frame2d<Scalar>::add_nodal_mass(Index node, Scalar mx, Scalar my, Scalar jz) {
  check_node("node", node);
  const Scalar v[3] = {mx, my, jz};
  const char* names[3] = {"mx", "my", "jz"};
  for (int i = 0; i < 3; ++i)
    if (!(std::isfinite(v[i]) && v[i] >= Scalar(0))) throw InvalidArgument(names[i], "must be finite and >= 0");
  touch();
  for (int i = 0; i < 3; ++i) nodal_mass_[slot(node, static_cast<Dof>(i))] += v[i];
}

// ---- Frame2d: assembly ----------------------------------------------------------

template <typename Scalar>
void Frame2d<Scalar>::assemble() {
  if (elements_.empty()) throw InvalidArgument("frame", "has no members");
  const Index nd = 3 * n_nodes();
  equation_.assign(static_cast<std::size_t>(nd), -1);
  eq_slot_.clear();
  for (Index g = 0; g < nd; ++g)
    if (!restrained_[static_cast<std::size_t>(g)]) {
      equation_[static_cast<std::size_t>(g)] = static_cast<Index>(eq_slot_.size());
      eq_slot_.push_back(g);
    }
  const Index n = static_cast<Index>(eq_slot_.size());
  if (n == 0) throw InvalidArgument("frame", "has no free DOF (every DOF is restrained)");

  std::vector<Eigen::Triplet<Scalar, int>> tk, tm;
  tk.reserve(elements_.size() * 36);
  tm.reserve(elements_.size() * 36 + static_cast<std::size_t>(nd));
  full_mr_x_ = Vector::Zero(nd);
  full_mr_y_ = Vector::Zero(nd);
  element_mass_ = Scalar(0);
  for (const Element& e : elements_) {
    const Member& m = members_[static_cast<std::size_t>(e.member)];
    const Node a = nodes_[static_cast<std::size_t>(e.node1)], b = nodes_[static_cast<std::size_t>(e.node2)];
    const Matrix6<Scalar> ke = beam_column_global_stiffness(m.section, a.x, a.y, b.x, b.y);
    const Matrix6<Scalar> me = beam_column_global_mass(m.section, a.x, a.y, b.x, b.y, options_.mass_kind);
    element_mass_ += m.section.rho * m.section.A * Scalar(std::hypot(b.x - a.x, b.y - a.y));
    Index g[6];
    for (int i = 0; i < 3; ++i) {
      g[i] = 3 * e.node1 + i;
      g[3 + i] = 3 * e.node2 + i;
    }
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        // rigid-body inertia over all DOFs, restrained included
        if (j % 3 == 0) full_mr_x_(g[i]) += me(i, j);
        if (j % 3 == 1) full_mr_y_(g[i]) += me(i, j);
        const Index ei = equation_[static_cast<std::size_t>(g[i])];
        const Index ej = equation_[static_cast<std::size_t>(g[j])];
        if (ei < 0 || ej < 0) continue;
        if (ke(i, j) != Scalar(0)) tk.emplace_back(int(ei), int(ej), ke(i, j));
        if (me(i, j) != Scalar(0)) tm.emplace_back(int(ei), int(ej), me(i, j));
      }
    }
  }
  nodal_mass_sum_[0] = nodal_mass_sum_[1] = nodal_mass_sum_[2] = Scalar(0);
  for (Index g = 0; g < nd; ++g) {
    const Scalar mg = nodal_mass_[static_cast<std::size_t>(g)];
    nodal_mass_sum_[g % 3] += mg;
    if (g % 3 == 0) full_mr_x_(g) += mg;
    if (g % 3 == 1) full_mr_y_(g) += mg;
    const Index eg = equation_[static_cast<std::size_t>(g)];
    if (eg >= 0 && mg != Scalar(0)) tm.emplace_back(int(eg), int(eg), mg);
  }
  K_.resize(n, n);
  M_.resize(n, n);
  K_.setFromTriplets(tk.begin(), tk.end());
  M_.setFromTriplets(tm.begin(), tm.end());
  K_.makeCompressed();
  M_.makeCompressed();
  assembled_ = true;
}

// ---- Frame2d: sizes and topology --------------------------------------------------

template <typename Scalar>
auto Frame2d<Scalar>::n_dofs() const -> Index {
  require_assembled();
  return static_cast<Index>(eq_slot_.size());
}

template <typename Scalar>
auto Frame2d<Scalar>::node(Index i) const -> const Node& {
  check_node("node", i);
  return nodes_[static_cast<std::size_t>(i)];
}

template <typename Scalar>
auto Frame2d<Scalar>::member(Index i) const -> const Member& {
  if (i < 0 || i >= n_members()) throw InvalidArgument("member", "index out of range");
  return members_[static_cast<std::size_t>(i)];
}

template <typename Scalar>
auto Frame2d<Scalar>::element(Index i) const -> const Element& {
  if (i < 0 || i >= n_elements()) throw InvalidArgument("element", "index out of range");
  return elements_[static_cast<std::size_t>(i)];
}

template <typename Scalar>
auto Frame2d<Scalar>::equation(Index node, Dof dof) const -> Index {
  require_assembled();
  check_node("node", node);
  return equation_[slot(node, dof)];
}

template <typename Scalar>
auto Frame2d<Scalar>::equation_node(Index eq) const -> Index {
  return eq_slot(eq) / 3;
}

template <typename Scalar>
Dof Frame2d<Scalar>::equation_dof(Index eq) const {
  return static_cast<Dof>(eq_slot(eq) % 3);
}

// ---- Frame2d: matrices ------------------------------------------------------------

template <typename Scalar>
auto Frame2d<Scalar>::stiffness() const -> const SparseMatrix& {
  require_assembled();
  return K_;
}

template <typename Scalar>
auto Frame2d<Scalar>::mass() const -> const SparseMatrix& {
  require_assembled();
  return M_;
}

template <typename Scalar>
auto Frame2d<Scalar>::rayleigh_damping(const RayleighCoefficients<Scalar>& c) const -> SparseMatrix {
  require_assembled();
  if (!(std::isfinite(c.alpha) && std::isfinite(c.beta) && c.alpha >= Scalar(0) && c.beta >= Scalar(0)))
    throw InvalidArgument("coefficients", "alpha and beta must be finite and >= 0");
  SparseMatrix C = c.alpha * M_ + c.beta * K_;
  C.makeCompressed();
  return C;
}

template <typename Scalar>
auto Frame2d<Scalar>::ground_acceleration_load(Dof dir) const -> Vector {
  const Vector& mr = full_mr(dir);
  Vector p(n_dofs());
  for (Index e = 0; e < p.size(); ++e) p(e) = -mr(eq_slot_[static_cast<std::size_t>(e)]);
  return p;
}

template <typename Scalar>
Scalar Frame2d<Scalar>::rigid_body_mass(Dof dir) const {
  const Vector& mr = full_mr(dir);
  Scalar s = Scalar(0);
  for (Index g = static_cast<Index>(dir); g < mr.size(); g += 3) s += mr(g);
  return s;
}

template <typename Scalar>
Scalar Frame2d<Scalar>::member_mass() const {
  require_assembled();
  return element_mass_;
}

template <typename Scalar>
Scalar Frame2d<Scalar>::nodal_mass(Dof dof) const {
  require_assembled();
  return nodal_mass_sum_[static_cast<int>(dof)];
}

template <typename Scalar>
auto Frame2d<Scalar>::level_selector(const std::vector<std::vector<Index>>& levels, Dof dof) const
    -> SparseMatrix {
  require_assembled();
  check_levels(levels);
  std::vector<Eigen::Triplet<Scalar, int>> t;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const Scalar w = Scalar(1) / Scalar(levels[i].size());
    for (Index nd : levels[i]) {
      const Index e = equation(nd, dof);
      if (e >= 0) t.emplace_back(int(i), int(e), w);
    }
  }
  SparseMatrix S(static_cast<Index>(levels.size()), n_dofs());
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  return S;
}

template <typename Scalar>
auto Frame2d<Scalar>::storey_force_matrix(const std::vector<std::vector<Index>>& levels) const -> SparseMatrix {
  require_assembled();
  if (levels.size() < 2) throw DimensionError("levels", "must list at least two levels");
  check_levels(levels);
  std::vector<Eigen::Triplet<Scalar, int>> t;
  for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
    for (Index nd : levels[k + 1]) {
      const Index e = equation(nd, Dof::Ux);
      if (e >= 0) t.emplace_back(int(e), int(k), Scalar(1));
    }
    for (Index nd : levels[k]) {
      const Index e = equation(nd, Dof::Ux);
      if (e >= 0) t.emplace_back(int(e), int(k), Scalar(-1));
    }
  }
  SparseMatrix B(n_dofs(), static_cast<Index>(levels.size()) - 1);
  B.setFromTriplets(t.begin(), t.end());
  B.makeCompressed();
  return B;
}

template <typename Scalar>
auto Frame2d<Scalar>::point_load(Index node, Dof dof, Scalar value) const -> Vector {
  Vector f = Vector::Zero(n_dofs());
  const Index e = equation(node, dof);
  if (e < 0) throw InvalidArgument("node", "DOF is restrained: a load there does not act on the model");
  f(e) = value;
  return f;
}

// ---- Frame2d: private helpers -----------------------------------------------------

template <typename Scalar>
void Frame2d<Scalar>::check_node(const char* name, Index node) const {
  if (node < 0 || node >= n_nodes()) throw InvalidArgument(name, "is not a node of the frame");
}

template <typename Scalar>
void Frame2d<Scalar>::check_levels(const std::vector<std::vector<Index>>& levels) const {
  for (const auto& l : levels) {
    if (l.empty()) throw InvalidArgument("levels", "every level must list at least one node");
    for (Index nd : l) check_node("levels", nd);
  }
}

template <typename Scalar>
void Frame2d<Scalar>::require_assembled() const {
  if (!assembled_)
    throw InvalidArgument("frame", "is not assembled: call assemble() after the last change");
}

template <typename Scalar>
auto Frame2d<Scalar>::eq_slot(Index eq) const -> Index {
  require_assembled();
  if (eq < 0 || eq >= static_cast<Index>(eq_slot_.size())) throw InvalidArgument("eq", "out of range");
  return eq_slot_[static_cast<std::size_t>(eq)];
}

template <typename Scalar>
auto Frame2d<Scalar>::full_mr(Dof dir) const -> const Vector& {
  require_assembled();
  if (dir == Dof::Rz) throw InvalidArgument("dir", "must be Ux or Uy (a translation)");
  return dir == Dof::Ux ? full_mr_x_ : full_mr_y_;
}

}  // namespace structures
}  // namespace adastab
