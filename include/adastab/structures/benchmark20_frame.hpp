// adastab/structures/benchmark20_frame.hpp -- the finite-element reference
// model (RM) of thesis Sec. 5.2: the N-S moment-resisting frame of the
// 20-storey benchmark building (Ohtori et al., J. Eng. Mech. 130(4), 2004),
// built from the vendored data in data/benchmark20/ (provenance in its
// README). docs/reference_model.md explains every choice below and how the
// model differs from the thesis' ANSYS model and the benchmark.
//
// Model (defaults)
// ----------------
//  * Geometry: 6 column lines, 5 bays of 6.096 m; 22 storeys from the B-2
//    base: B-1, Ground (L1), L2, ..., L20, Roof (L21), storey heights and
//    elevations from floor_masses_and_heights.csv (3.6576, 3.6576, 5.4864,
//    19 x 3.9624 m; 80.77 m above ground).
//  * Members (member_sections_by_storey_siwalan_opensees.csv): per storey the
//    exterior columns (lines 1 and 6, 15x15 in. boxes), the interior columns
//    (lines 2-5, W24, bending about the strong axis) and the beams at the top
//    of the storey (W30/W27/W24/W21, column "beam_at_top_of_storey_tcl_model").
//    Properties: aisc_w_shapes_v15_subset.csv (A, Ix) and
//    box_columns_15x15_computed.csv (A, I). Rigid beam-column joints, centre-
//    line dimensions, each member split into elements_per_member (4, as the
//    thesis) Euler-Bernoulli beam-column elements (beam_column.hpp).
//  * Steel: E = 204 GPa (the value of the OpenSees re-implementation; the
//    thesis does not state E), density 7850 kg/m^3 for the members' own
//    (consistent) mass.
//  * Supports (thesis Sec. 5.2): column bases at B-2 clamped ("fixed in the
//    ground"); every node of the Ground (L1) floor restrained horizontally
//    ("the first floor is assumed to be restrained from horizontal movement").
//  * Seismic masses: the per-frame column of floor_masses_and_heights.csv at
//    every level B-1 .. Roof (half the building's mass, the benchmark's values;
//    SeismicMassSet::Thesis uses the Sec. 5.2 text values instead),
//    distributed evenly along the level's beams ("distributed evenly on every
//    above-ground level", Sec. 5.2) as tributary nodal masses, on ux and uy
//    (SeismicMassPlacement::ColumnLines puts them on the six joints instead).
//  * The 20 floors of the simplified model are L2 .. Roof (thesis: the
//    basement and the first floor are not modelled by the SM). floor_selector
//    averages the horizontal displacement of each floor's six joints;
//    actuator_matrix applies one actuator force per column line between two
//    consecutive levels, storey 1 acting between L1 and L2 (thesis (5.36)-
//    (5.42): six actuators per storey, 6 Z2 f_a).
//
// Errors (all adastab::InvalidArgument, message naming the file, line,
// column and storey): a missing or unreadable file, a malformed CSV (field
// count, quotes, a number that does not parse), a level table with
// non-consecutive indices, non-positive heights or elevations that do not add
// up, a member table that does not cover every storey (or covers one twice, or
// one that does not exist), storey heights that disagree between the two
// tables, a section designation absent from both property tables, no level
// named "Ground...", invalid options.
#pragma once

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"
#include "adastab/structures/csv_table.hpp"
#include "adastab/structures/frame2d.hpp"

namespace adastab {
namespace structures {

/// Which seismic masses the levels carry.
enum class SeismicMassSet {
  Benchmark,  ///< floor_masses_and_heights.csv, column seismic_mass_per_NS_frame_kg (B-1 .. Roof)
  Thesis      ///< Sec. 5.2 text: L1 2.54e5, L2 2.70e5, L3-L20 2.63e5, Roof 2.79e5 kg; none below L1
};

/// Where a level's seismic mass is put.
enum class SeismicMassPlacement {
  ColumnLines,  ///< equally on the column-line joints of the level (ux and uy)
  AlongFloor    ///< uniformly along the level's beams (tributary lengths; ux and uy)
};

enum class BaseSupport {
  Fixed,  ///< clamped column bases (the thesis)
  Pinned  ///< ux, uy fixed, rotation free (the OpenSees re-implementation)
};

struct Benchmark20Options {
  int elements_per_member = 4;                          ///< thesis: 4
  MassMatrixKind mass_kind = MassMatrixKind::Consistent;
  double elastic_modulus = 2.04e11;                     ///< [Pa]
  double steel_density = 7850.0;                        ///< [kg/m^3]; 0 = massless members
  bool shear_deformation = false;                       ///< Timoshenko shear flexibility (see below)
  double poisson_ratio = 0.3;                           ///< G = E / (2 (1 + nu)) when shear_deformation
  SeismicMassSet seismic_masses = SeismicMassSet::Benchmark;
  SeismicMassPlacement mass_placement = SeismicMassPlacement::AlongFloor;  ///< thesis: "distributed evenly"
  bool vertical_seismic_mass = true;                    ///< seismic masses also on uy (vertical modes)
  BaseSupport base_support = BaseSupport::Fixed;
  bool restrain_ground_level = true;                    ///< thesis: first floor restrained horizontally
  int bays = 5;                                         ///< N-S frame
  double bay_width = 6.096;                             ///< 20 ft [m]
  // Shear areas when shear_deformation: W shapes d * t_w, boxes 2 (b - t) t.
};

/// The assembled reference model and the maps the studies need.
struct Benchmark20Frame {
  using Index = Eigen::Index;
  using SparseMatrix = Frame2d<double>::SparseMatrix;

  Frame2d<double> frame;                              ///< assembled
  std::vector<std::string> level_names;               ///< [0] = "B-2 (base)", then the CSV's levels
  std::vector<double> level_elevations;               ///< above the B-2 base [m]
  std::vector<std::vector<Index>> level_joints;       ///< column-line joint nodes of each level
  std::vector<std::vector<Index>> level_floor_nodes;  ///< joints + beam interior nodes (empty for the base)
  int ground_level = -1;                              ///< index of "Ground (L1)" in the level lists
  std::vector<int> floor_levels;                      ///< levels of the SM floors (L2 .. Roof)
  Eigen::VectorXd storey_heights;                     ///< height below each SM floor [m]
  Eigen::VectorXd floor_seismic_masses;               ///< seismic mass placed on each SM floor [kg]
  double seismic_mass_total = 0.0;                    ///< all seismic masses placed (every level) [kg]
  SparseMatrix floor_selector;                        ///< floors x n: mean ux of each floor's joints
  SparseMatrix actuator_matrix;                       ///< n x floors: storey actuator distribution
  Eigen::VectorXd ground_load;                        ///< p_g: f = p_g x_g'' (horizontal)

  Index n_dofs() const { return frame.n_dofs(); }
  Index n_floors() const { return static_cast<Index>(floor_levels.size()); }
};

/// Builds and assembles the RM from the CSV files in `data_dir`
/// (normally <source>/data/benchmark20). See the header comment.
Benchmark20Frame build_benchmark20_frame(const std::string& data_dir, const Benchmark20Options& opt = {});

}  // namespace structures
}  // namespace adastab
