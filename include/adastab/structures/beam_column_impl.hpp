#pragma once
// The bodies of the beam-column element matrices (beam_column.hpp; thesis Sec. 5.2).
#include <cmath>

#include "adastab/structures/beam_column.hpp"

namespace adastab {
namespace structures {

namespace detail {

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

template <typename Scalar>
Matrix6<Scalar> beam_column_local_mass(const BeamSection<Scalar>& s, Scalar L,
                                       MassMatrixKind kind) {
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

template <typename Scalar>
Matrix6<Scalar> beam_column_global_stiffness(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                             Scalar x2, Scalar y2) {
  const Matrix6<Scalar> T = beam_column_rotation(x1, y1, x2, y2);
  const Matrix6<Scalar> k = beam_column_local_stiffness(s, Scalar(std::hypot(x2 - x1, y2 - y1)));
  return T.transpose() * k * T;
}

template <typename Scalar>
Matrix6<Scalar> beam_column_global_mass(const BeamSection<Scalar>& s, Scalar x1, Scalar y1,
                                        Scalar x2, Scalar y2,
                                        MassMatrixKind kind) {
  const Matrix6<Scalar> T = beam_column_rotation(x1, y1, x2, y2);
  const Matrix6<Scalar> m = beam_column_local_mass(s, Scalar(std::hypot(x2 - x1, y2 - y1)), kind);
  return T.transpose() * m * T;
}

}  // namespace structures
}  // namespace adastab
