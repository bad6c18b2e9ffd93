// adastab/structures/frame2d.hpp -- a plane frame of beam-column elements
// assembled into sparse stiffness and mass matrices: the finite-element
// reference model (RM) of thesis Sec. 5.2 is one of these
// (structures/benchmark20_frame.hpp builds it from the benchmark data).
//
// Model
// -----
//  Nodes in the x-y plane (x horizontal, y up), three DOFs each: ux, uy, rz
//  (counter-clockwise). Members join two nodes; each member is split into
//  n_sub equal beam-column elements (structures/beam_column.hpp; the thesis
//  used 4 per member, which is the default of FrameOptions). Supports are
//  restrained DOFs (zero displacement relative to the ground); nodal masses
//  (the seismic masses) are added to the translational (and optionally
//  rotational) DOFs. Equations are numbered over the free DOFs only, node by
//  node; CHOLMOD reorders for fill anyway.
//
//  Equation of motion, in displacements relative to the ground, thesis (5.33)
//  written for the FE frame:
//
//      M d'' + C d' + K d = f(t),   f(t) = p_g x_g''(t) + B_a f_a(t) + ...,
//
//  with p_g = -(M_full r)_free (ground_acceleration_load): r is the rigid-body
//  translation of EVERY DOF (free and restrained) in the excitation direction,
//  so that with a consistent mass the inertia coupling of the free DOFs to the
//  moving supports is kept (for a lumped mass p_g = -M r_free). The thesis'
//  sign in (5.33) is the opposite (+M 1 x_e''); that only flips the sign of
//  the record.
//
//  Damping: Rayleigh, C = alpha M + beta K (thesis Sec. 5.2), see
//  RayleighCoefficients and thesis-notes item 15 for the two readings of the
//  thesis' coefficients.
//
//  Storeys, floors and actuators: given the joint nodes of each level, the
//  level selector S (rows = levels) averages the horizontal displacements of
//  a level's nodes, so S d, S d', S d'' are the floor displacements, velocities
//  and accelerations (restrained DOFs count as 0). storey_force_matrix gives
//  B_a (columns = storeys): one actuator per node line acting between level
//  k-1 and level k pushes +1 N on every node of level k and -1 N on every node
//  of level k-1, the discrete form of thesis (5.41) f = 6 Z2 f_a when a level
//  has six nodes (the thesis author's ANSYS interface applies the actuator
//  force at each of the six column-line nodes of a floor, see
//  data/benchmark20/README.md Sec. 2).
//
// Preconditions (checked)
// -----------------------
//  Node coordinates finite; member end nodes exist and differ; n_sub >= 1;
//  section properties as in beam_column.hpp; nodal masses finite and >= 0;
//  the frame is assembled (assemble()) before any matrix is read, and not
//  modified afterwards without assembling again; level lists non-empty with
//  existing nodes. Whether K is positive definite (enough supports) is a
//  property of the model: the sparse solvers that factorise it report it.
//
// @throws adastab::InvalidArgument (or DimensionError) naming the argument.
#pragma once

#include <Eigen/Sparse>
#include <cmath>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"
#include "adastab/structures/beam_column.hpp"

namespace adastab {
namespace structures {

/// The three DOFs of a node.
enum class Dof : int { Ux = 0, Uy = 1, Rz = 2 };

/// Rayleigh damping C = alpha M + beta K.
template <typename Scalar = double>
struct RayleighCoefficients {
  Scalar alpha = Scalar(0);  ///< [1/s]
  Scalar beta = Scalar(0);   ///< [s]

  /// The thesis' values (Sec. 5.2): alpha = 0.015277, beta = 0.12466. As
  /// thesis-notes item 15 shows they are what 5 % damping at 0.205 Hz and
  /// 0.597 Hz gives when the frequencies are used in Hz instead of rad/s;
  /// applied to a model in SI units (omega in rad/s) they give
  /// zeta(omega) = alpha/(2 omega) + beta omega/2, i.e. about 8.6 % at
  /// 0.205 Hz and rapidly growing damping above it. This is the default.
  static RayleighCoefficients thesis() { return {Scalar(0.015277), Scalar(0.12466)}; }

  /// Damping ratio zeta at the two frequencies f1, f2 [Hz], computed in rad/s
  /// (the standard reading): w = 2 pi f, alpha = 2 zeta w1 w2/(w1 + w2),
  /// beta = 2 zeta/(w1 + w2). For (0.05, 0.205, 0.597): alpha = 0.0959,
  /// beta = 0.01985.
  static RayleighCoefficients from_damping_ratio(Scalar zeta, Scalar f1_hz, Scalar f2_hz) {
    check(zeta, f1_hz, f2_hz);
    const Scalar pi = Scalar(3.14159265358979323846264338327950288L);
    const Scalar w1 = Scalar(2) * pi * f1_hz, w2 = Scalar(2) * pi * f2_hz;
    return {Scalar(2) * zeta * w1 * w2 / (w1 + w2), Scalar(2) * zeta / (w1 + w2)};
  }

  /// The thesis' reading: the same formulas with the frequencies in Hz used
  /// as if they were angular frequencies. (0.05, 0.205, 0.597) gives
  /// alpha = 0.015260, beta = 0.12469 (the thesis prints 0.015277, 0.12466).
  static RayleighCoefficients from_damping_ratio_hz_as_rad(Scalar zeta, Scalar f1_hz,
                                                           Scalar f2_hz) {
    check(zeta, f1_hz, f2_hz);
    return {Scalar(2) * zeta * f1_hz * f2_hz / (f1_hz + f2_hz), Scalar(2) * zeta / (f1_hz + f2_hz)};
  }

  /// Modal damping ratio this C gives at frequency f [Hz] (omega in rad/s).
  Scalar damping_ratio_at(Scalar f_hz) const {
    const Scalar w = Scalar(2) * Scalar(3.14159265358979323846264338327950288L) * f_hz;
    return alpha / (Scalar(2) * w) + beta * w / Scalar(2);
  }

 private:
  static void check(Scalar zeta, Scalar f1, Scalar f2) {
    if (!(std::isfinite(zeta) && zeta >= Scalar(0)))
      throw InvalidArgument("zeta", "must be finite and >= 0");
    if (!(std::isfinite(f1) && f1 > Scalar(0))) throw InvalidArgument("f1_hz", "must be finite and > 0");
    if (!(std::isfinite(f2) && f2 > Scalar(0))) throw InvalidArgument("f2_hz", "must be finite and > 0");
  }
};

/// Options of a Frame2d.
struct FrameOptions {
  int elements_per_member = 4;  ///< n_sub of add_member(); the thesis used 4
  MassMatrixKind mass_kind = MassMatrixKind::Consistent;  ///< element mass matrix
};

template <typename Scalar = double>
class Frame2d {
 public:
  using Index = Eigen::Index;
  using SparseMatrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  struct Node {
    Scalar x, y;
  };
  struct Element {
    Index node1, node2;  ///< end nodes (node1 -> node2 defines the local axis)
    Index member;        ///< the member this element belongs to
  };
  struct Member {
    Index node1, node2;
    BeamSection<Scalar> section;
    std::vector<Index> nodes;  ///< n_sub + 1 nodes from node1 to node2 (ends included)
    Index first_element;       ///< elements first_element .. first_element + n_sub - 1
    int n_sub;                 ///< number of elements of the member
    std::string label;
  };

  explicit Frame2d(FrameOptions options = {}) : options_(options) {
    if (options_.elements_per_member < 1)
      throw InvalidArgument("options.elements_per_member", "must be >= 1");
  }

  const FrameOptions& options() const noexcept { return options_; }

  // ---- building -------------------------------------------------------------

  Index add_node(Scalar x, Scalar y) {
    if (!(std::isfinite(x) && std::isfinite(y))) throw InvalidArgument("x, y", "must be finite");
    touch();
    nodes_.push_back({x, y});
    restrained_.insert(restrained_.end(), {false, false, false});
    nodal_mass_.insert(nodal_mass_.end(), {Scalar(0), Scalar(0), Scalar(0)});
    return static_cast<Index>(nodes_.size()) - 1;
  }

  /// Member from node1 to node2 split into options().elements_per_member elements.
  Index add_member(Index node1, Index node2, const BeamSection<Scalar>& section,
                   std::string label = {}) {
    return add_member(node1, node2, section, options_.elements_per_member, std::move(label));
  }

  /// Member from node1 to node2 split into n_sub equal elements; the n_sub - 1
  /// interior nodes are created here (Member::nodes lists them in order).
  Index add_member(Index node1, Index node2, const BeamSection<Scalar>& section, int n_sub,
                   std::string label) {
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

  /// Fixes one DOF of a node (zero displacement relative to the ground).
  void restrain(Index node, Dof dof) {
    check_node("node", node);
    touch();
    restrained_[slot(node, dof)] = true;
  }

  /// Fixes all three DOFs of a node (a clamped support).
  void restrain_all(Index node) {
    restrain(node, Dof::Ux);
    restrain(node, Dof::Uy);
    restrain(node, Dof::Rz);
  }

  bool is_restrained(Index node, Dof dof) const {
    check_node("node", node);
    return restrained_[slot(node, dof)];
  }

  /// Adds a concentrated mass mx (on ux), my (on uy) and rotary inertia jz.
  void add_nodal_mass(Index node, Scalar mx, Scalar my, Scalar jz = Scalar(0)) {
    check_node("node", node);
    const Scalar v[3] = {mx, my, jz};
    const char* names[3] = {"mx", "my", "jz"};
    for (int i = 0; i < 3; ++i)
      if (!(std::isfinite(v[i]) && v[i] >= Scalar(0))) throw InvalidArgument(names[i], "must be finite and >= 0");
    touch();
    for (int i = 0; i < 3; ++i) nodal_mass_[slot(node, static_cast<Dof>(i))] += v[i];
  }

  // ---- assembly -------------------------------------------------------------

  /// Numbers the free DOFs and assembles K, M (free DOFs only) and the
  /// rigid-body inertia vectors. Must be called again after any change.
  void assemble() {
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

  bool assembled() const noexcept { return assembled_; }

  // ---- sizes and topology ---------------------------------------------------

  Index n_nodes() const noexcept { return static_cast<Index>(nodes_.size()); }
  Index n_elements() const noexcept { return static_cast<Index>(elements_.size()); }
  Index n_members() const noexcept { return static_cast<Index>(members_.size()); }
  /// Number of free DOFs = size of K and M.
  Index n_dofs() const {
    require_assembled();
    return static_cast<Index>(eq_slot_.size());
  }
  const Node& node(Index i) const {
    check_node("node", i);
    return nodes_[static_cast<std::size_t>(i)];
  }
  const Member& member(Index i) const {
    if (i < 0 || i >= n_members()) throw InvalidArgument("member", "index out of range");
    return members_[static_cast<std::size_t>(i)];
  }
  const Element& element(Index i) const {
    if (i < 0 || i >= n_elements()) throw InvalidArgument("element", "index out of range");
    return elements_[static_cast<std::size_t>(i)];
  }

  /// Equation number of (node, dof), or -1 when that DOF is restrained.
  Index equation(Index node, Dof dof) const {
    require_assembled();
    check_node("node", node);
    return equation_[slot(node, dof)];
  }
  /// Node of equation eq.
  Index equation_node(Index eq) const { return eq_slot(eq) / 3; }
  /// DOF of equation eq.
  Dof equation_dof(Index eq) const { return static_cast<Dof>(eq_slot(eq) % 3); }

  // ---- matrices ---------------------------------------------------------------

  /// Stiffness on the free DOFs (both triangles stored), symmetric positive
  /// semidefinite, definite when the supports prevent every rigid motion.
  const SparseMatrix& stiffness() const {
    require_assembled();
    return K_;
  }
  /// Mass on the free DOFs (both triangles stored): element masses plus nodal masses.
  const SparseMatrix& mass() const {
    require_assembled();
    return M_;
  }
  /// C = alpha M + beta K on the free DOFs.
  SparseMatrix rayleigh_damping(const RayleighCoefficients<Scalar>& c) const {
    require_assembled();
    if (!(std::isfinite(c.alpha) && std::isfinite(c.beta) && c.alpha >= Scalar(0) && c.beta >= Scalar(0)))
      throw InvalidArgument("coefficients", "alpha and beta must be finite and >= 0");
    SparseMatrix C = c.alpha * M_ + c.beta * K_;
    C.makeCompressed();
    return C;
  }

  /// p_g = -(M_full r)_free: the load per unit ground acceleration in
  /// direction dir (Ux or Uy), so f(t) = p_g x_g''(t) (see the header comment).
  Vector ground_acceleration_load(Dof dir = Dof::Ux) const {
    const Vector& mr = full_mr(dir);
    Vector p(n_dofs());
    for (Index e = 0; e < p.size(); ++e) p(e) = -mr(eq_slot_[static_cast<std::size_t>(e)]);
    return p;
  }

  /// r' M_full r: the total translational mass of the model in direction dir
  /// over all DOFs (restrained ones included): element masses + nodal masses.
  Scalar rigid_body_mass(Dof dir = Dof::Ux) const {
    const Vector& mr = full_mr(dir);
    Scalar s = Scalar(0);
    for (Index g = static_cast<Index>(dir); g < mr.size(); g += 3) s += mr(g);
    return s;
  }

  /// Sum of rho A L over all elements (the mass of the members themselves).
  Scalar member_mass() const {
    require_assembled();
    return element_mass_;
  }

  /// Sum of the nodal masses added on DOF `dof` (all nodes, restrained included).
  Scalar nodal_mass(Dof dof) const {
    require_assembled();
    return nodal_mass_sum_[static_cast<int>(dof)];
  }

  /// Level selector S (levels.size() x n_dofs()): row i is the average of the
  /// DOF `dof` over the nodes of levels[i] (a restrained DOF contributes 0).
  SparseMatrix level_selector(const std::vector<std::vector<Index>>& levels, Dof dof = Dof::Ux) const {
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

  /// Storey actuator distribution B_a (n_dofs() x (levels.size() - 1)):
  /// column k is +1 on ux of every node of levels[k+1] and -1 on ux of every
  /// node of levels[k] (restrained DOFs dropped): one actuator force of 1 N per
  /// node line, acting between the two levels (thesis (5.41)).
  SparseMatrix storey_force_matrix(const std::vector<std::vector<Index>>& levels) const {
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

  /// Load vector on the free DOFs with `value` on (node, dof) and 0 elsewhere.
  Vector point_load(Index node, Dof dof, Scalar value) const {
    Vector f = Vector::Zero(n_dofs());
    const Index e = equation(node, dof);
    if (e < 0) throw InvalidArgument("node", "DOF is restrained: a load there does not act on the model");
    f(e) = value;
    return f;
  }

 private:
  std::size_t slot(Index node, Dof dof) const {
    return static_cast<std::size_t>(3 * node + static_cast<Index>(dof));
  }
  void check_node(const char* name, Index node) const {
    if (node < 0 || node >= n_nodes()) throw InvalidArgument(name, "is not a node of the frame");
  }
  void check_levels(const std::vector<std::vector<Index>>& levels) const {
    for (const auto& l : levels) {
      if (l.empty()) throw InvalidArgument("levels", "every level must list at least one node");
      for (Index nd : l) check_node("levels", nd);
    }
  }
  void require_assembled() const {
    if (!assembled_)
      throw InvalidArgument("frame", "is not assembled: call assemble() after the last change");
  }
  void touch() noexcept { assembled_ = false; }
  Index eq_slot(Index eq) const {
    require_assembled();
    if (eq < 0 || eq >= static_cast<Index>(eq_slot_.size())) throw InvalidArgument("eq", "out of range");
    return eq_slot_[static_cast<std::size_t>(eq)];
  }
  const Vector& full_mr(Dof dir) const {
    require_assembled();
    if (dir == Dof::Rz) throw InvalidArgument("dir", "must be Ux or Uy (a translation)");
    return dir == Dof::Ux ? full_mr_x_ : full_mr_y_;
  }

  FrameOptions options_;
  std::vector<Node> nodes_;
  std::vector<Member> members_;
  std::vector<Element> elements_;
  std::vector<bool> restrained_;     // 3 per node
  std::vector<Scalar> nodal_mass_;   // 3 per node
  // assembled
  bool assembled_ = false;
  std::vector<Index> equation_;      // per global DOF slot
  std::vector<Index> eq_slot_;       // per equation
  SparseMatrix K_, M_;
  Vector full_mr_x_, full_mr_y_;     // M_full r over all slots
  Scalar element_mass_ = Scalar(0);
  Scalar nodal_mass_sum_[3] = {Scalar(0), Scalar(0), Scalar(0)};
};

}  // namespace structures
}  // namespace adastab
