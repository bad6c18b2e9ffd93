// The 20-storey reference model built from data/benchmark20
// (adastab/structures/benchmark20_frame.hpp, thesis Sec. 5.2): double-only, compiled once.
#include "adastab/structures/benchmark20_frame.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

#include "adastab/structures/csv_table.hpp"

namespace adastab {
namespace structures {

namespace detail {
namespace {

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

int integer_field(const CsvTable& t, std::size_t r, std::size_t c) {
  const double v = t.number(r, c);
  if (v != std::floor(v) || std::abs(v) > 1e9)
    throw InvalidArgument("file", t.where(t.line_of(r)) + ", column '" + t.header()[c] +
                                      "': expected an integer, found '" + t.text(r, c) + "'");
  return static_cast<int>(v);
}

struct SectionRecord {
  double A = 0, I = 0, shear_area = 0;
};

std::map<std::string, SectionRecord> read_w_shapes(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t cd = t.column("designation"), ca = t.column("A_m2"), ci = t.column("Ix_m4"),
                    cdd = t.column("d_in"), ctw = t.column("tw_in");
  std::map<std::string, SectionRecord> out;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::string name = upper(t.text(r, cd));
    SectionRecord s;
    s.A = t.number(r, ca);
    s.I = t.number(r, ci);
    s.shear_area = t.number(r, cdd) * t.number(r, ctw) * 0.0254 * 0.0254;
    if (name.empty() || !(s.A > 0) || !(s.I > 0) || !(s.shear_area > 0))
      throw InvalidArgument("file", t.where(t.line_of(r)) +
                                        ": designation empty or A, Ix, d, tw not positive");
    if (!out.emplace(name, s).second)
      throw InvalidArgument("file", t.where(t.line_of(r)) + ": duplicate designation '" + name + "'");
  }
  return out;
}

std::map<std::string, SectionRecord> read_boxes(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t cd = t.column("designation"), ca = t.column("A_m2"), ci = t.column("I_m4"),
                    cb = t.column("b_in"), ct = t.column("t_in");
  std::map<std::string, SectionRecord> out;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::string name = upper(t.text(r, cd));
    SectionRecord s;
    s.A = t.number(r, ca);
    s.I = t.number(r, ci);
    const double b = t.number(r, cb) * 0.0254, th = t.number(r, ct) * 0.0254;
    s.shear_area = 2.0 * (b - th) * th;
    if (name.empty() || !(s.A > 0) || !(s.I > 0) || !(s.shear_area > 0))
      throw InvalidArgument("file", t.where(t.line_of(r)) +
                                        ": designation empty or A, I, b, t not positive (or t >= b)");
    if (!out.emplace(name, s).second)
      throw InvalidArgument("file", t.where(t.line_of(r)) + ": duplicate designation '" + name + "'");
  }
  return out;
}

}  // namespace
}  // namespace detail

/// Builds and assembles the RM from the CSV files in `data_dir`
/// (normally <source>/data/benchmark20). See the header comment.
Benchmark20Frame build_benchmark20_frame(const std::string& data_dir, const Benchmark20Options& opt) {
  using Index = Eigen::Index;
  // ---- options -----------------------------------------------------------------
  if (opt.elements_per_member < 1) throw InvalidArgument("options.elements_per_member", "must be >= 1");
  if (!(std::isfinite(opt.elastic_modulus) && opt.elastic_modulus > 0))
    throw InvalidArgument("options.elastic_modulus", "must be finite and > 0");
  if (!(std::isfinite(opt.steel_density) && opt.steel_density >= 0))
    throw InvalidArgument("options.steel_density", "must be finite and >= 0");
  if (!(std::isfinite(opt.poisson_ratio) && opt.poisson_ratio > -1.0 && opt.poisson_ratio < 0.5))
    throw InvalidArgument("options.poisson_ratio", "must be in (-1, 0.5)");
  if (opt.bays < 1) throw InvalidArgument("options.bays", "must be >= 1");
  if (!(std::isfinite(opt.bay_width) && opt.bay_width > 0))
    throw InvalidArgument("options.bay_width", "must be finite and > 0");

  const std::string dir = data_dir.empty() ? std::string(".") : data_dir;
  const std::string f_levels = dir + "/floor_masses_and_heights.csv";
  const std::string f_members = dir + "/member_sections_by_storey_siwalan_opensees.csv";
  const std::string f_w = dir + "/aisc_w_shapes_v15_subset.csv";
  const std::string f_box = dir + "/box_columns_15x15_computed.csv";

  // ---- levels ------------------------------------------------------------------
  const CsvTable lv = CsvTable::read(f_levels);
  const std::size_t c_idx = lv.column("level_index_from_B2"), c_name = lv.column("level_name"),
                    c_h = lv.column("storey_height_below_m"),
                    c_el = lv.column("elevation_above_B2_base_m"),
                    c_m = lv.column("seismic_mass_per_NS_frame_kg");
  const std::size_t n_storeys = lv.rows();
  if (n_storeys < 2) throw InvalidArgument("file", "'" + f_levels + "' must list at least two levels");
  Benchmark20Frame out;
  out.level_names.push_back("B-2 (base)");
  out.level_elevations.push_back(0.0);
  std::vector<double> heights, masses;
  double elev = 0.0;
  for (std::size_t r = 0; r < n_storeys; ++r) {
    const std::string at = lv.where(lv.line_of(r));
    if (detail::integer_field(lv, r, c_idx) != static_cast<int>(r) + 1)
      throw InvalidArgument("file", at + ": level_index_from_B2 must be " + std::to_string(r + 1) +
                                        " (levels consecutive from 1)");
    const double h = lv.number(r, c_h), e = lv.number(r, c_el), m = lv.number(r, c_m);
    if (!(h > 0)) throw InvalidArgument("file", at + ": storey_height_below_m must be > 0");
    if (!(m >= 0)) throw InvalidArgument("file", at + ": seismic_mass_per_NS_frame_kg must be >= 0");
    elev += h;
    if (std::abs(e - elev) > 1e-3)
      throw InvalidArgument("file", at + ": elevation_above_B2_base_m (" + lv.text(r, c_el) +
                                        ") is not the sum of the storey heights (" +
                                        std::to_string(elev) + ")");
    out.level_names.push_back(lv.text(r, c_name));
    out.level_elevations.push_back(e);
    heights.push_back(h);
    masses.push_back(m);
  }
  for (std::size_t l = 1; l < out.level_names.size(); ++l)
    if (detail::upper(out.level_names[l]).rfind("GROUND", 0) == 0) {
      if (out.ground_level >= 0)
        throw InvalidArgument("file", "'" + f_levels + "' has two levels named 'Ground...'");
      out.ground_level = static_cast<int>(l);
    }
  if (out.ground_level < 0)
    throw InvalidArgument("file", "'" + f_levels +
                                      "' has no level named 'Ground...': the first floor restrained "
                                      "horizontally (thesis Sec. 5.2) cannot be placed");
  const int n_levels = static_cast<int>(out.level_names.size());  // incl. the base
  const int n_above = n_levels - 1 - out.ground_level;
  if (n_above < 1) throw InvalidArgument("file", "'" + f_levels + "' has no level above 'Ground'");

  // ---- members -----------------------------------------------------------------
  const auto w_shapes = detail::read_w_shapes(f_w);
  const auto boxes = detail::read_boxes(f_box);
  const CsvTable mt = CsvTable::read(f_members);
  const std::size_t m_idx = mt.column("storey_index"), m_h = mt.column("storey_height_m"),
                    m_ext = mt.column("exterior_column_(lines_1_and_6)"),
                    m_int = mt.column("interior_column_(lines_2_to_5)"),
                    m_beam = mt.column("beam_at_top_of_storey_tcl_model");
  std::vector<int> row_of(n_storeys, -1);
  for (std::size_t r = 0; r < mt.rows(); ++r) {
    const int s = detail::integer_field(mt, r, m_idx);
    const std::string at = mt.where(mt.line_of(r));
    if (s < 1 || s > static_cast<int>(n_storeys))
      throw InvalidArgument("file", at + ": storey_index " + std::to_string(s) +
                                        " is not a storey of '" + f_levels + "' (1.." +
                                        std::to_string(n_storeys) + ")");
    if (row_of[static_cast<std::size_t>(s - 1)] >= 0)
      throw InvalidArgument("file", at + ": storey " + std::to_string(s) + " is listed twice");
    row_of[static_cast<std::size_t>(s - 1)] = static_cast<int>(r);
  }
  for (std::size_t s = 0; s < n_storeys; ++s)
    if (row_of[s] < 0)
      throw InvalidArgument("file", "member table '" + f_members + "' does not cover storey " +
                                        std::to_string(s + 1) + " (below level '" +
                                        out.level_names[s + 1] + "'): every storey of '" + f_levels +
                                        "' needs its columns and beam");

  const double E = opt.elastic_modulus;
  const double G = E / (2.0 * (1.0 + opt.poisson_ratio));
  auto section = [&](std::size_t r, std::size_t c, const char* role) {
    const std::string name = detail::upper(mt.text(r, c));
    const std::string at = mt.where(mt.line_of(r)) + ", column '" + mt.header()[c] + "'";
    if (name.empty()) throw InvalidArgument("file", at + ": no " + std::string(role) + " section given");
    const detail::SectionRecord* rec = nullptr;
    auto iw = w_shapes.find(name);
    if (iw != w_shapes.end()) rec = &iw->second;
    auto ib = boxes.find(name);
    if (ib != boxes.end()) rec = &ib->second;
    if (rec == nullptr)
      throw InvalidArgument("file", at + ": section '" + name + "' is in neither '" + f_w +
                                        "' nor '" + f_box + "'");
    BeamSection<double> s;
    s.E = E;
    s.A = rec->A;
    s.I = rec->I;
    s.rho = opt.steel_density;
    s.name = name;
    if (opt.shear_deformation) {
      s.shear_area = rec->shear_area;
      s.G = G;
    }
    return s;
  };

  // ---- frame ---------------------------------------------------------------------
  FrameOptions fo;
  fo.elements_per_member = opt.elements_per_member;
  fo.mass_kind = opt.mass_kind;
  Frame2d<double> fr(fo);
  const int lines = opt.bays + 1;
  out.level_joints.assign(static_cast<std::size_t>(n_levels), {});
  out.level_floor_nodes.assign(static_cast<std::size_t>(n_levels), {});
  for (int l = 0; l < n_levels; ++l)
    for (int c = 0; c < lines; ++c)
      out.level_joints[static_cast<std::size_t>(l)].push_back(
          fr.add_node(c * opt.bay_width, out.level_elevations[static_cast<std::size_t>(l)]));
  // beams of each level, for the floor node lists and the AlongFloor masses
  std::vector<std::vector<Index>> level_beams(static_cast<std::size_t>(n_levels));
  for (std::size_t s = 0; s < n_storeys; ++s) {
    const std::size_t r = static_cast<std::size_t>(row_of[s]);
    const std::string at = mt.where(mt.line_of(r));
    if (std::abs(mt.number(r, m_h) - heights[s]) > 1e-3)
      throw InvalidArgument("file", at + ": storey_height_m " + mt.text(r, m_h) +
                                        " differs from the height of storey " + std::to_string(s + 1) +
                                        " in '" + f_levels + "' (" + std::to_string(heights[s]) + ")");
    const BeamSection<double> ext = section(r, m_ext, "exterior column");
    const BeamSection<double> in = section(r, m_int, "interior column");
    const BeamSection<double> beam = section(r, m_beam, "beam");
    const auto& below = out.level_joints[s];
    const auto& above = out.level_joints[s + 1];
    for (int c = 0; c < lines; ++c) {
      const bool exterior = c == 0 || c == lines - 1;
      fr.add_member(below[static_cast<std::size_t>(c)], above[static_cast<std::size_t>(c)], exterior ? ext : in,
                    "column line " + std::to_string(c + 1) + ", storey " + std::to_string(s + 1));
    }
    for (int b = 0; b < opt.bays; ++b)
      level_beams[s + 1].push_back(fr.add_member(above[static_cast<std::size_t>(b)],
                                                 above[static_cast<std::size_t>(b) + 1], beam,
                                                 "beam bay " + std::to_string(b + 1) + ", level " +
                                                     out.level_names[s + 1]));
  }
  for (int l = 1; l < n_levels; ++l) {
    auto& fl = out.level_floor_nodes[static_cast<std::size_t>(l)];
    for (Index m : level_beams[static_cast<std::size_t>(l)]) {
      const auto& nodes = fr.member(m).nodes;
      for (Index nd : nodes)
        if (std::find(fl.begin(), fl.end(), nd) == fl.end()) fl.push_back(nd);
    }
  }

  // ---- supports ------------------------------------------------------------------
  for (Index nd : out.level_joints[0]) {
    fr.restrain(nd, Dof::Ux);
    fr.restrain(nd, Dof::Uy);
    if (opt.base_support == BaseSupport::Fixed) fr.restrain(nd, Dof::Rz);
  }
  if (opt.restrain_ground_level)
    for (Index nd : out.level_floor_nodes[static_cast<std::size_t>(out.ground_level)]) fr.restrain(nd, Dof::Ux);

  // ---- seismic masses ------------------------------------------------------------
  std::vector<double> level_mass(static_cast<std::size_t>(n_levels), 0.0);
  if (opt.seismic_masses == SeismicMassSet::Benchmark) {
    for (std::size_t s = 0; s < n_storeys; ++s) level_mass[s + 1] = masses[s];
  } else {
    if (n_above < 2)
      throw InvalidArgument("options.seismic_masses", "Thesis masses need at least two levels above Ground");
    for (int l = out.ground_level; l < n_levels; ++l) {
      double m = 2.63e5;
      if (l == out.ground_level) m = 2.54e5;
      else if (l == out.ground_level + 1) m = 2.70e5;
      else if (l == n_levels - 1) m = 2.79e5;
      level_mass[static_cast<std::size_t>(l)] = m;
    }
  }
  for (int l = 1; l < n_levels; ++l) {
    const double m = level_mass[static_cast<std::size_t>(l)];
    if (m == 0.0) continue;
    if (opt.mass_placement == SeismicMassPlacement::ColumnLines) {
      const auto& j = out.level_joints[static_cast<std::size_t>(l)];
      const double mj = m / double(j.size());
      for (Index nd : j) fr.add_nodal_mass(nd, mj, opt.vertical_seismic_mass ? mj : 0.0);
    } else {
      const double L = opt.bays * opt.bay_width;
      for (Index mb : level_beams[static_cast<std::size_t>(l)]) {
        const auto& nodes = fr.member(mb).nodes;
        for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
          const double le = std::abs(fr.node(nodes[k + 1]).x - fr.node(nodes[k]).x);
          const double half = 0.5 * m * le / L;
          const double hy = opt.vertical_seismic_mass ? half : 0.0;
          fr.add_nodal_mass(nodes[k], half, hy);
          fr.add_nodal_mass(nodes[k + 1], half, hy);
        }
      }
    }
    out.seismic_mass_total += m;
  }

  fr.assemble();

  // ---- SM floors, selector, actuators, ground load -------------------------------
  std::vector<std::vector<Index>> act_levels;
  act_levels.push_back(out.level_joints[static_cast<std::size_t>(out.ground_level)]);
  std::vector<std::vector<Index>> floors;
  out.storey_heights.resize(n_above);
  out.floor_seismic_masses.resize(n_above);
  for (int l = out.ground_level + 1; l < n_levels; ++l) {
    out.floor_levels.push_back(l);
    floors.push_back(out.level_joints[static_cast<std::size_t>(l)]);
    act_levels.push_back(out.level_joints[static_cast<std::size_t>(l)]);
    const int i = l - out.ground_level - 1;
    out.storey_heights(i) = heights[static_cast<std::size_t>(l - 1)];
    out.floor_seismic_masses(i) = level_mass[static_cast<std::size_t>(l)];
  }
  out.floor_selector = fr.level_selector(floors, Dof::Ux);
  out.actuator_matrix = fr.storey_force_matrix(act_levels);
  out.ground_load = fr.ground_acceleration_load(Dof::Ux);
  out.frame = std::move(fr);
  return out;
}

}  // namespace structures
}  // namespace adastab
