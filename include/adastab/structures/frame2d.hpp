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
//  RayleighCoefficients and docs/interpretations.md#rayleigh-coefficients for the two readings of the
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
  /// docs/interpretations.md#rayleigh-coefficients shows they are what 5 % damping at 0.205 Hz and
  /// 0.597 Hz gives when the frequencies are used in Hz instead of rad/s;
  /// applied to a model in SI units (omega in rad/s) they give
  /// zeta(omega) = alpha/(2 omega) + beta omega/2, i.e. about 8.6 % at
  /// 0.205 Hz and rapidly growing damping above it. This is the default.
  static RayleighCoefficients thesis() { return {Scalar(0.015277), Scalar(0.12466)}; }

  /// Damping ratio zeta at the two frequencies f1, f2 [Hz], computed in rad/s
  /// (the standard reading): w = 2 pi f, alpha = 2 zeta w1 w2/(w1 + w2),
  /// beta = 2 zeta/(w1 + w2). For (0.05, 0.205, 0.597): alpha = 0.0959,
  /// beta = 0.01985.
  static RayleighCoefficients from_damping_ratio(Scalar zeta, Scalar f1_hz, Scalar f2_hz);

  /// The thesis' reading: the same formulas with the frequencies in Hz used
  /// as if they were angular frequencies. (0.05, 0.205, 0.597) gives
  /// alpha = 0.015260, beta = 0.12469 (the thesis prints 0.015277, 0.12466).
  static RayleighCoefficients from_damping_ratio_hz_as_rad(Scalar zeta, Scalar f1_hz, Scalar f2_hz);

  /// Modal damping ratio this C gives at frequency f [Hz] (omega in rad/s).
  Scalar damping_ratio_at(Scalar f_hz) const;

 private:
  static void check(Scalar zeta, Scalar f1, Scalar f2);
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

  explicit Frame2d(FrameOptions options = {});

  const FrameOptions& options() const noexcept { return options_; }

  // ---- building -------------------------------------------------------------

  Index add_node(Scalar x, Scalar y);

  /// Member from node1 to node2 split into options().elements_per_member elements.
  Index add_member(Index node1, Index node2, const BeamSection<Scalar>& section, std::string label = {});

  /// Member from node1 to node2 split into n_sub equal elements; the n_sub - 1
  /// interior nodes are created here (Member::nodes lists them in order).
  Index add_member(Index node1, Index node2, const BeamSection<Scalar>& section, int n_sub, std::string label);

  /// Fixes one DOF of a node (zero displacement relative to the ground).
  void restrain(Index node, Dof dof);

  /// Fixes all three DOFs of a node (a clamped support).
  void restrain_all(Index node);

  bool is_restrained(Index node, Dof dof) const;

  /// Adds a concentrated mass mx (on ux), my (on uy) and rotary inertia jz.
  void add_nodal_mass(Index node, Scalar mx, Scalar my, Scalar jz = Scalar(0));

  // ---- assembly -------------------------------------------------------------

  /// Numbers the free DOFs and assembles K, M (free DOFs only) and the
  /// rigid-body inertia vectors. Must be called again after any change.
  void assemble();

  bool assembled() const noexcept { return assembled_; }

  // ---- sizes and topology ---------------------------------------------------

  Index n_nodes() const noexcept { return static_cast<Index>(nodes_.size()); }
  Index n_elements() const noexcept { return static_cast<Index>(elements_.size()); }
  Index n_members() const noexcept { return static_cast<Index>(members_.size()); }
  /// Number of free DOFs = size of K and M.
  Index n_dofs() const;
  const Node& node(Index i) const;
  const Member& member(Index i) const;
  const Element& element(Index i) const;

  /// Equation number of (node, dof), or -1 when that DOF is restrained.
  Index equation(Index node, Dof dof) const;
  /// Node of equation eq.
  Index equation_node(Index eq) const;
  /// DOF of equation eq.
  Dof equation_dof(Index eq) const;

  // ---- matrices ---------------------------------------------------------------

  /// Stiffness on the free DOFs (both triangles stored), symmetric positive
  /// semidefinite, definite when the supports prevent every rigid motion.
  const SparseMatrix& stiffness() const;
  /// Mass on the free DOFs (both triangles stored): element masses plus nodal masses.
  const SparseMatrix& mass() const;
  /// C = alpha M + beta K on the free DOFs.
  SparseMatrix rayleigh_damping(const RayleighCoefficients<Scalar>& c) const;

  /// p_g = -(M_full r)_free: the load per unit ground acceleration in
  /// direction dir (Ux or Uy), so f(t) = p_g x_g''(t) (see the header comment).
  Vector ground_acceleration_load(Dof dir = Dof::Ux) const;

  /// r' M_full r: the total translational mass of the model in direction dir
  /// over all DOFs (restrained ones included): element masses + nodal masses.
  Scalar rigid_body_mass(Dof dir = Dof::Ux) const;

  /// Sum of rho A L over all elements (the mass of the members themselves).
  Scalar member_mass() const;

  /// Sum of the nodal masses added on DOF `dof` (all nodes, restrained included).
  Scalar nodal_mass(Dof dof) const;

  /// Level selector S (levels.size() x n_dofs()): row i is the average of the
  /// DOF `dof` over the nodes of levels[i] (a restrained DOF contributes 0).
  SparseMatrix level_selector(const std::vector<std::vector<Index>>& levels, Dof dof = Dof::Ux) const;

  /// Storey actuator distribution B_a (n_dofs() x (levels.size() - 1)):
  /// column k is +1 on ux of every node of levels[k+1] and -1 on ux of every
  /// node of levels[k] (restrained DOFs dropped): one actuator force of 1 N per
  /// node line, acting between the two levels (thesis (5.41)).
  SparseMatrix storey_force_matrix(const std::vector<std::vector<Index>>& levels) const;

  /// Load vector on the free DOFs with `value` on (node, dof) and 0 elsewhere.
  Vector point_load(Index node, Dof dof, Scalar value) const;

 private:
  std::size_t slot(Index node, Dof dof) const {
    return static_cast<std::size_t>(3 * node + static_cast<Index>(dof));
  }
  void check_node(const char* name, Index node) const;
  void check_levels(const std::vector<std::vector<Index>>& levels) const;
  void require_assembled() const;
  void touch() noexcept { assembled_ = false; }
  Index eq_slot(Index eq) const;
  const Vector& full_mr(Dof dir) const;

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

#include "adastab/structures/frame2d_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace structures {
extern template struct RayleighCoefficients<double>;
extern template class Frame2d<double>;
}  // namespace structures
}  // namespace adastab
