// adastab/structures/beam_column.hpp -- the 2-D beam-column finite element of the
// reference frame model (thesis Sec. 5.2, "Reference model definition").
//
// Element
// -------
//  A straight prismatic two-node element in the x-y plane with three degrees of
//  freedom per node: displacements (u, v) and the rotation theta about z
//  (counter-clockwise positive). Local order: [u1, v1, theta1, u2, v2, theta2],
//  u along the element axis from node 1 to node 2, v normal to it.
//
//  Stiffness: linear-elastic bar (EA) plus Euler-Bernoulli bending (EI), cubic
//  Hermite transverse and linear axial shape functions, which reproduce the
//  exact static end-load response of the member (J.S. Przemieniecki, "Theory
//  of Matrix Structural Analysis", McGraw-Hill 1968, Ch. 5 "Stiffness
//  properties of structural elements"; R.D. Cook, D.S. Malkus, M.E. Plesha,
//  R.J. Witt, "Concepts and Applications of Finite Element Analysis", 4th ed.,
//  Wiley 2002, Ch. 2, plane beam and frame elements):
//
//      k = EA/L [1 -1; -1 1]                                  on (u1, u2)
//      k = EI/(L^3 (1+Phi)) [ 12    6L          -12   6L
//                              6L   (4+Phi)L^2  -6L   (2-Phi)L^2
//                             -12  -6L           12  -6L
//                              6L   (2-Phi)L^2  -6L   (4+Phi)L^2 ]  on (v1, t1, v2, t2)
//
//  with Phi = 12 EI / (G A_s L^2). Phi = 0 (the default, shear_area = 0) is the
//  Euler-Bernoulli element this model uses; Phi > 0 adds the shear flexibility
//  of a Timoshenko beam (Przemieniecki Ch. 5, beam with shear deformation),
//  offered only to show how much shear deformation moves the frequencies (the
//  thesis' ANSYS BEAM188 is a Timoshenko element).
//
//  Consistent mass (same shape functions, m = rho A L; Przemieniecki Ch. 11
//  "Inertia properties of structural elements", Cook et al. Sec. 11.3):
//
//      m/6 [2 1; 1 2]                                         on (u1, u2)
//      m/420 [ 156   22L   54   -13L
//               22L   4L^2  13L  -3L^2
//               54    13L   156  -22L
//              -13L  -3L^2 -22L   4L^2 ]                      on (v1, t1, v2, t2)
//
//  (the Euler-Bernoulli consistent mass; it is also used when Phi > 0).
//
//  Lumped mass: m/2 on each translation of each node, and rotary inertia
//  m L^2 / 24 at each node (the moment of inertia of the half element, a rod of
//  mass m/2 and length L/2, about the node), so that the lumped matrix stays
//  positive definite. It is rotation invariant, so local = global.
//
//  Global matrices: with c = cos(phi), s = sin(phi) of the element axis,
//  T = blkdiag(R, R), R = [c s 0; -s c 0; 0 0 1] maps global to local DOFs,
//  and K_g = T' k T, M_g = T' m T (the usual congruence, Cook et al. Ch. 2).
//
// Preconditions (checked)
// -----------------------
//  E > 0, A > 0, I > 0, rho >= 0, shear_area >= 0 and, when shear_area > 0,
//  G > 0; element length L > 0; every value finite.
//
// @throws adastab::InvalidArgument a section property or a coordinate that
//                                  violates the above (the message names it).
#pragma once

#include <Eigen/Dense>
#include <string>

#include "adastab/core/error.hpp"

namespace adastab {
namespace structures {

/// Cross-section and material of a prismatic member (SI units throughout).
template <typename Scalar>
struct BeamSection {
  Scalar E = Scalar(0);           ///< Young's modulus [Pa]
  Scalar A = Scalar(0);           ///< cross-section area [m^2]
  Scalar I = Scalar(0);           ///< second moment of area about the bending axis [m^4]
  Scalar rho = Scalar(0);         ///< density [kg/m^3]; 0 = massless member
  Scalar shear_area = Scalar(0);  ///< effective shear area [m^2]; 0 = Euler-Bernoulli
  Scalar G = Scalar(0);           ///< shear modulus [Pa]; used only when shear_area > 0
  std::string name;               ///< designation, for messages (e.g. "W24X335")
};

/// Which element mass matrix to use.
enum class MassMatrixKind {
  Consistent,  ///< the consistent mass of the Hermite/linear shape functions
  Lumped       ///< diagonal: m/2 per translation, m L^2/24 rotary inertia per node
};

template <typename Scalar>
using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;

namespace detail {

/// "section '<name>'" (or "section" for an unnamed one), for messages.
std::string section_label(const std::string& name);

/// Checks the section's preconditions (header comment). @throws InvalidArgument.
template <typename Scalar>
void check_section(const BeamSection<Scalar>& s);

/// Checks L finite and > 0. @throws InvalidArgument.
template <typename Scalar>
void check_length(Scalar L);

}  // namespace detail

/// Element stiffness in local coordinates (see the header comment).
template <typename Scalar>
Matrix6<Scalar> beam_column_local_stiffness(const BeamSection<Scalar>& s, Scalar L);

/// Element mass in local coordinates (see the header comment).
template <typename Scalar>
Matrix6<Scalar> beam_column_local_mass(const BeamSection<Scalar>& s, Scalar L,
                                       MassMatrixKind kind = MassMatrixKind::Consistent);

/// T = blkdiag(R, R), R = [c s 0; -s c 0; 0 0 1]: local = T * global for the
/// element from (x1, y1) to (x2, y2).
template <typename Scalar>
Matrix6<Scalar> beam_column_rotation(Scalar x1, Scalar y1, Scalar x2, Scalar y2);

/// Element stiffness in global coordinates, DOFs [ux1, uy1, rz1, ux2, uy2, rz2].
template <typename Scalar>
Matrix6<Scalar> beam_column_global_stiffness(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                             Scalar x2, Scalar y2);

/// Element mass in global coordinates, DOFs [ux1, uy1, rz1, ux2, uy2, rz2].
template <typename Scalar>
Matrix6<Scalar> beam_column_global_mass(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                        Scalar x2, Scalar y2,
                                        MassMatrixKind kind = MassMatrixKind::Consistent);

}  // namespace structures
}  // namespace adastab

#include "adastab/structures/beam_column_impl.hpp"  // bodies: other Scalar types instantiate implicitly

namespace adastab {
namespace structures {
namespace detail {
extern template void check_section<double>(const BeamSection<double>&);
extern template void check_length<double>(double);
}  // namespace detail
extern template Matrix6<double> beam_column_local_stiffness<double>(const BeamSection<double>&, double);
extern template Matrix6<double> beam_column_local_mass<double>(const BeamSection<double>&, double,
                                                               MassMatrixKind);
extern template Matrix6<double> beam_column_rotation<double>(double, double, double, double);
extern template Matrix6<double> beam_column_global_stiffness<double>(const BeamSection<double>&, double, double,
                                                                     double, double);
extern template Matrix6<double> beam_column_global_mass<double>(const BeamSection<double>&, double, double,
                                                                double, double, MassMatrixKind);
}  // namespace structures
}  // namespace adastab
