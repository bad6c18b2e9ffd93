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
#include <cmath>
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

inline std::string section_label(const std::string& name) {
  return name.empty() ? std::string("section") : "section '" + name + "'";
}

template <typename Scalar>
void check_section(const BeamSection<Scalar>& s) {
  using std::isfinite;
  const std::string who = section_label(s.name);
  auto bad = [&](const char* what) { throw InvalidArgument("section", who + ": " + what); };
  if (!(isfinite(s.E) && s.E > Scalar(0))) bad("E must be finite and > 0");
  if (!(isfinite(s.A) && s.A > Scalar(0))) bad("A must be finite and > 0");
  if (!(isfinite(s.I) && s.I > Scalar(0))) bad("I must be finite and > 0");
  if (!(isfinite(s.rho) && s.rho >= Scalar(0))) bad("rho must be finite and >= 0");
  if (!(isfinite(s.shear_area) && s.shear_area >= Scalar(0)))
    bad("shear_area must be finite and >= 0");
  if (s.shear_area > Scalar(0) && !(isfinite(s.G) && s.G > Scalar(0)))
    bad("G must be finite and > 0 when shear_area > 0");
}

template <typename Scalar>
void check_length(Scalar L) {
  if (!(std::isfinite(L) && L > Scalar(0)))
    throw InvalidArgument("length", "must be finite and > 0 (coincident or non-finite end nodes)");
}

}  // namespace detail

/// Element stiffness in local coordinates (see the header comment).
template <typename Scalar>
Matrix6<Scalar> beam_column_local_stiffness(const BeamSection<Scalar>& s, Scalar L) {
  detail::check_section(s);
  detail::check_length(L);
  const Scalar phi =
      s.shear_area > Scalar(0) ? Scalar(12) * s.E * s.I / (s.G * s.shear_area * L * L) : Scalar(0);
  const Scalar ea = s.E * s.A / L;
  const Scalar b = s.E * s.I / (L * L * L * (Scalar(1) + phi));
  const Scalar L2 = L * L;
  Matrix6<Scalar> k = Matrix6<Scalar>::Zero();
  k(0, 0) = ea;
  k(0, 3) = -ea;
  k(3, 0) = -ea;
  k(3, 3) = ea;
  // bending block on (1, 2, 4, 5)
  const int id[4] = {1, 2, 4, 5};
  const Scalar kb[4][4] = {{Scalar(12), Scalar(6) * L, Scalar(-12), Scalar(6) * L},
                           {Scalar(6) * L, (Scalar(4) + phi) * L2, Scalar(-6) * L, (Scalar(2) - phi) * L2},
                           {Scalar(-12), Scalar(-6) * L, Scalar(12), Scalar(-6) * L},
                           {Scalar(6) * L, (Scalar(2) - phi) * L2, Scalar(-6) * L, (Scalar(4) + phi) * L2}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) k(id[i], id[j]) = b * kb[i][j];
  return k;
}

/// Element mass in local coordinates (see the header comment).
template <typename Scalar>
Matrix6<Scalar> beam_column_local_mass(const BeamSection<Scalar>& s, Scalar L,
                                       MassMatrixKind kind = MassMatrixKind::Consistent) {
  detail::check_section(s);
  detail::check_length(L);
  const Scalar m = s.rho * s.A * L;
  Matrix6<Scalar> mm = Matrix6<Scalar>::Zero();
  if (kind == MassMatrixKind::Lumped) {
    const Scalar half = m / Scalar(2), rot = m * L * L / Scalar(24);
    mm.diagonal() << half, half, rot, half, half, rot;
    return mm;
  }
  const Scalar a = m / Scalar(6);
  mm(0, 0) = Scalar(2) * a;
  mm(0, 3) = a;
  mm(3, 0) = a;
  mm(3, 3) = Scalar(2) * a;
  const Scalar c = m / Scalar(420);
  const Scalar L2 = L * L;
  const int id[4] = {1, 2, 4, 5};
  const Scalar mb[4][4] = {{Scalar(156), Scalar(22) * L, Scalar(54), Scalar(-13) * L},
                           {Scalar(22) * L, Scalar(4) * L2, Scalar(13) * L, Scalar(-3) * L2},
                           {Scalar(54), Scalar(13) * L, Scalar(156), Scalar(-22) * L},
                           {Scalar(-13) * L, Scalar(-3) * L2, Scalar(-22) * L, Scalar(4) * L2}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) mm(id[i], id[j]) = c * mb[i][j];
  return mm;
}

/// T = blkdiag(R, R), R = [c s 0; -s c 0; 0 0 1]: local = T * global for the
/// element from (x1, y1) to (x2, y2).
template <typename Scalar>
Matrix6<Scalar> beam_column_rotation(Scalar x1, Scalar y1, Scalar x2, Scalar y2) {
  using std::isfinite;
  if (!(isfinite(x1) && isfinite(y1) && isfinite(x2) && isfinite(y2)))
    throw InvalidArgument("coordinates", "must be finite");
  const Scalar L = std::hypot(x2 - x1, y2 - y1);
  detail::check_length(L);
  const Scalar c = (x2 - x1) / L, s = (y2 - y1) / L;
  Matrix6<Scalar> T = Matrix6<Scalar>::Zero();
  for (int o = 0; o < 6; o += 3) {
    T(o, o) = c;
    T(o, o + 1) = s;
    T(o + 1, o) = -s;
    T(o + 1, o + 1) = c;
    T(o + 2, o + 2) = Scalar(1);
  }
  return T;
}

/// Element stiffness in global coordinates, DOFs [ux1, uy1, rz1, ux2, uy2, rz2].
template <typename Scalar>
Matrix6<Scalar> beam_column_global_stiffness(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                             Scalar x2, Scalar y2) {
  const Matrix6<Scalar> T = beam_column_rotation(x1, y1, x2, y2);
  const Matrix6<Scalar> k = beam_column_local_stiffness(s, Scalar(std::hypot(x2 - x1, y2 - y1)));
  return T.transpose() * k * T;
}

/// Element mass in global coordinates, DOFs [ux1, uy1, rz1, ux2, uy2, rz2].
template <typename Scalar>
Matrix6<Scalar> beam_column_global_mass(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                        Scalar x2, Scalar y2,
                                        MassMatrixKind kind = MassMatrixKind::Consistent) {
  const Matrix6<Scalar> T = beam_column_rotation(x1, y1, x2, y2);
  const Matrix6<Scalar> m = beam_column_local_mass(s, Scalar(std::hypot(x2 - x1, y2 - y1)), kind);
  return T.transpose() * m * T;
}

}  // namespace structures
}  // namespace adastab
