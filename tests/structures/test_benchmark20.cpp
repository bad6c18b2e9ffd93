// Tests of structures/benchmark20_frame.hpp: the finite-element reference model
// (RM) of the 20-storey benchmark's N-S frame, built from the vendored
// data/benchmark20 CSV files.
// Oracles: the CSV files read here independently (seismic masses, section
// areas -> member steel mass, storey heights), the benchmark's published
// natural frequencies (data/benchmark20/README.md) within a stated band,
// discretisation convergence (4 vs 8 elements per member), and damaged copies
// of the data files for the error paths. Prints the first ten frequencies next
// to the thesis' Table 5.5 and the published values, and the time of one
// Newmark step on the RM over the whole El Centro record.
#include <gtest/gtest.h>

#include <adastab/structures/benchmark20_frame.hpp>
#include <adastab/structures/modal.hpp>
#include <adastab/structures/newmark.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace adastab::structures;
namespace fs = std::filesystem;

const std::string kData = std::string(ADASTAB_SOURCE_DIR) + "/data/benchmark20";

// Table 5.5 of the thesis (ANSYS model) and the benchmark's values as quoted
// in data/benchmark20/README.md ("Ohtori Frequency", siwalan README 872b67f).
const double kThesis[10] = {0.2050, 0.5973, 1.0158, 1.1299, 1.2334, 1.5065, 2.3849, 3.1561, 3.5264, 3.6236};
const double kPublished[10] = {0.261, 0.753, 1.299, 1.827, 2.398, 2.442, 2.923, 3.006, 3.632, 3.683};

// Plain CSV rows (no quoted commas before the columns used here).
std::vector<std::vector<std::string>> rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    out.push_back(f);
  }
  return out;
}

const Benchmark20Frame& rm() {
  static const Benchmark20Frame b = build_benchmark20_frame(kData);
  return b;
}

TEST(Benchmark20, BuildsTheFrameFromTheVendoredData) {
  const auto& b = rm();
  // 23 levels x 6 lines of joints; 22 x 6 columns + 22 x 5 beams = 242 members x 4 elements
  EXPECT_EQ(b.frame.n_members(), 242);
  EXPECT_EQ(b.frame.n_elements(), 968);
  EXPECT_EQ(b.frame.n_nodes(), 23 * 6 + 242 * 3);
  // 3 DOFs per node minus 6 clamped bases (18) minus ux of the 21 Ground-floor nodes
  EXPECT_EQ(b.n_dofs(), 3 * b.frame.n_nodes() - 18 - 21);
  ASSERT_EQ(b.n_floors(), 20);
  EXPECT_EQ(b.level_names[static_cast<std::size_t>(b.ground_level)], "Ground (L1)");
  EXPECT_EQ(b.level_names[static_cast<std::size_t>(b.floor_levels.front())], "L2");
  EXPECT_EQ(b.level_names[static_cast<std::size_t>(b.floor_levels.back())], "Roof (L21)");
  EXPECT_NEAR(b.storey_heights(0), 5.4864, 1e-12);
  for (int i = 1; i < 20; ++i) EXPECT_NEAR(b.storey_heights(i), 3.9624, 1e-12);
  EXPECT_NEAR(b.storey_heights.sum(), 80.772, 1e-9);  // 265 ft above ground
  EXPECT_EQ(b.floor_selector.rows(), 20);
  EXPECT_EQ(b.floor_selector.cols(), b.n_dofs());
  EXPECT_EQ(b.actuator_matrix.rows(), b.n_dofs());
  EXPECT_EQ(b.actuator_matrix.cols(), 20);
  EXPECT_EQ(b.ground_load.size(), b.n_dofs());
  std::printf("RM: %ld nodes, %ld elements, %ld free DOFs (thesis ANSYS model: 892 elements, 5040 DOF)\n",
              static_cast<long>(b.frame.n_nodes()), static_cast<long>(b.frame.n_elements()),
              static_cast<long>(b.n_dofs()));
}

TEST(Benchmark20, TotalMassIsTheCsvSeismicMassPlusTheSteel) {
  // seismic masses and storey heights, read here
  const auto lv = rows(kData + "/floor_masses_and_heights.csv");
  double seismic = 0, above_ground = 0;
  std::vector<double> h;
  for (std::size_t r = 1; r < lv.size(); ++r) {
    const double m = std::stod(lv[r][5]);
    seismic += m;
    if (r > 2) above_ground += m;  // L2 .. Roof
    h.push_back(std::stod(lv[r][2]));
  }
  // member steel: A from the property tables, lengths from the geometry
  std::map<std::string, double> area;
  for (const auto& f : {kData + "/aisc_w_shapes_v15_subset.csv", kData + "/box_columns_15x15_computed.csv"}) {
    const auto t = rows(f);
    const auto col = std::find(t[0].begin(), t[0].end(), "A_m2") - t[0].begin();
    for (std::size_t r = 1; r < t.size(); ++r) area[t[r][0]] = std::stod(t[r][static_cast<std::size_t>(col)]);
  }
  const auto mt = rows(kData + "/member_sections_by_storey_siwalan_opensees.csv");
  double steel_volume = 0;
  for (std::size_t r = 1; r < mt.size(); ++r) {
    const double hs = h[r - 1];
    steel_volume += 2 * hs * area.at(mt[r][3]) + 4 * hs * area.at(mt[r][4]) + 5 * 6.096 * area.at(mt[r][5]);
  }
  const double steel = 7850 * steel_volume;
  const auto& b = rm();
  EXPECT_NEAR(b.seismic_mass_total / seismic, 1.0, 1e-14);
  EXPECT_NEAR(b.frame.member_mass() / steel, 1.0, 1e-12);
  EXPECT_NEAR(b.frame.rigid_body_mass(Dof::Ux) / (seismic + steel), 1.0, 1e-12);
  EXPECT_NEAR(b.frame.rigid_body_mass(Dof::Uy) / (seismic + steel), 1.0, 1e-12);
  EXPECT_NEAR(b.floor_seismic_masses.sum() / above_ground, 1.0, 1e-14);
  std::printf("RM mass: seismic %.6e kg (L2..Roof %.6e kg; thesis: 5.543e6), steel %.6e kg (thesis: 5.80e5), "
              "total %.6e kg\n",
              seismic, above_ground, steel, seismic + steel);
  // massless members: exactly the CSV's seismic mass
  Benchmark20Options o;
  o.steel_density = 0.0;
  o.mass_kind = MassMatrixKind::Lumped;
  const auto b0 = build_benchmark20_frame(kData, o);
  EXPECT_NEAR(b0.frame.rigid_body_mass(Dof::Ux) / seismic, 1.0, 1e-14);
  // the thesis' Sec. 5.2 masses: 2.54e5 + 2.70e5 + 18 x 2.63e5 + 2.79e5
  o = Benchmark20Options{};
  o.seismic_masses = SeismicMassSet::Thesis;
  const auto bt = build_benchmark20_frame(kData, o);
  EXPECT_NEAR(bt.seismic_mass_total, 2.54e5 + 2.70e5 + 18 * 2.63e5 + 2.79e5, 1e-6);
}

TEST(Benchmark20, FirstTenFrequenciesAgainstThesisAndPublished) {
  const auto& b = rm();
  const auto t0 = std::chrono::steady_clock::now();
  const ModalResult r = lowest_modes(b.frame.stiffness(), b.frame.mass(), 10);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("RM modal analysis: %d subspace iterations (p = %d), %.2f s wall\n", r.iterations, r.subspace_size,
              secs);
  std::printf(" mode |  RM [Hz]  | thesis Table 5.5 | RM/thesis | published | RM/published | horiz. participation\n");
  const Eigen::VectorXd& p = b.ground_load;
  const double mtot = b.frame.rigid_body_mass(Dof::Ux);
  for (int i = 0; i < 10; ++i) {
    const double gamma = p.dot(r.modes.col(i));  // modal participation (M-normalised mode)
    std::printf("  %2d  |  %.4f   |      %.4f      |   %.3f   |   %.3f   |    %.3f     | %5.1f %%\n", i + 1,
                r.frequencies_hz(i), kThesis[i], r.frequencies_hz(i) / kThesis[i], kPublished[i],
                r.frequencies_hz(i) / kPublished[i], 100 * gamma * gamma / mtot);
    EXPECT_LT(r.residuals(i), 1e-12);
  }
  // Band: the first nine within 2 % of the published values, the tenth within 6 %
  // (our 10th is a vertical mode; see docs/reference_model.md).
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.frequencies_hz(i) / kPublished[i], 1.0, 0.02) << "mode " << i + 1;
  EXPECT_NEAR(r.frequencies_hz(9) / kPublished[9], 1.0, 0.06);
  // Discretisation converged: 8 elements per member move the first five by < 5e-4
  // (the change comes from the finer distribution of the floor masses along the beams).
  Benchmark20Options o;
  o.elements_per_member = 8;
  const auto b8 = build_benchmark20_frame(kData, o);
  const ModalResult r8 = lowest_modes(b8.frame.stiffness(), b8.frame.mass(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(r8.frequencies_hz(i) / r.frequencies_hz(i), 1.0, 5e-4);
  // Rayleigh damping of the thesis at the RM's first mode (omega in rad/s)
  std::printf("thesis Rayleigh damping (alpha %.6f, beta %.5f) at the RM's f1, f2: zeta = %.4f, %.4f\n",
              RayleighCoefficients<double>::thesis().alpha, RayleighCoefficients<double>::thesis().beta,
              RayleighCoefficients<double>::thesis().damping_ratio_at(r.frequencies_hz(0)),
              RayleighCoefficients<double>::thesis().damping_ratio_at(r.frequencies_hz(1)));
}

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

TEST(Benchmark20, NewmarkStepTimeOverTheElCentroRecord) {
  const auto& b = rm();
  const auto C = b.frame.rayleigh_damping(RayleighCoefficients<double>::thesis());
  const CsvTable rec = CsvTable::read(std::string(ADASTAB_SOURCE_DIR) + "/data/earthquakes/elcentro_1940_ns.csv");
  std::vector<double> ag(rec.rows());
  for (std::size_t i = 0; i < rec.rows(); ++i) ag[i] = rec.number(i, 1);
  const double h = 0.01, dt = 0.02;
  const int steps = 5000;  // 50 s
  const auto w0 = std::chrono::steady_clock::now();
  NewmarkAverageAcceleration nm(b.frame.mass(), C, b.frame.stiffness(), h);
  nm.set_output_selector(b.floor_selector);
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  Eigen::VectorXd f(b.n_dofs());
  double roof_peak = 0;
  const auto w1 = std::chrono::steady_clock::now();
  const double c1 = cpu_seconds();
  for (int k = 1; k <= steps; ++k) {
    const double t = k * h;
    const std::size_t i = std::min(static_cast<std::size_t>(t / dt), ag.size() - 2);
    const double s = std::min(1.0, (t - i * dt) / dt);
    f = b.ground_load * ((1 - s) * ag[i] + s * ag[i + 1]);
    nm.step(f);
    roof_peak = std::max(roof_peak, std::abs(nm.output_displacement()(19)));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w1).count();
  const double cpu = cpu_seconds() - c1;
  std::printf("RM Newmark (n = %ld, h = %.2f s): setup %.3f s; %d steps in %.3f s wall / %.3f s CPU = "
              "%.1f us wall / %.1f us CPU per step (%.3f x real time); El Centro roof peak %.3f m\n",
              static_cast<long>(b.n_dofs()), h, setup, steps, wall, cpu, 1e6 * wall / steps, 1e6 * cpu / steps,
              wall / (steps * h), roof_peak);
  EXPECT_TRUE(nm.displacement().allFinite());
  EXPECT_EQ(nm.factorisations(), 1);
  // plausibility only (the integrator itself is verified in test_frame2d):
  // an 80 m steel frame under El Centro sways by centimetres to decimetres
  EXPECT_GT(roof_peak, 0.02);
  EXPECT_LT(roof_peak, 1.0);
}

// ---------------------------------------------------------------------------
// Bad input: damaged copies of the data folder

class DamagedData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adastab_b20_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : {"floor_masses_and_heights.csv", "member_sections_by_storey_siwalan_opensees.csv",
                          "aisc_w_shapes_v15_subset.csv", "box_columns_15x15_computed.csv"})
      fs::copy_file(fs::path(kData) / f, dir_ / f);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Rewrites `file` line by line through `edit` (return false to drop a line);
  // the vendored files have CRLF line ends, the rewritten ones LF.
  template <typename Edit>
  void rewrite(const std::string& file, Edit edit) {
    std::ifstream in(dir_ / file);
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (edit(line)) lines.push_back(line);
    }
    in.close();
    std::ofstream out(dir_ / file, std::ios::trunc);
    for (const auto& l : lines) out << l << "\n";
  }

  std::string error_of_build() {
    try {
      build_benchmark20_frame(dir_.string());
    } catch (const adastab::InvalidArgument& e) {
      return e.what();
    }
    return "(no error)";
  }

  fs::path dir_;
};

#define EXPECT_CONTAINS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

TEST_F(DamagedData, IntactCopyBuilds) { EXPECT_EQ(error_of_build(), "(no error)"); }

TEST_F(DamagedData, MemberTableMissingAStorey) {
  rewrite("member_sections_by_storey_siwalan_opensees.csv", [](std::string& l) { return l.rfind("7,", 0) != 0; });
  const std::string m = error_of_build();
  EXPECT_CONTAINS(m, "does not cover storey 7");
  EXPECT_CONTAINS(m, "L6");
  EXPECT_CONTAINS(m, "member_sections_by_storey_siwalan_opensees.csv");
}

TEST_F(DamagedData, MemberTableListsAStoreyTwiceOrOneThatDoesNotExist) {
  rewrite("member_sections_by_storey_siwalan_opensees.csv", [](std::string& l) {
    if (l.rfind("8,", 0) == 0) l[0] = '9';
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "storey 9 is listed twice");
  rewrite("member_sections_by_storey_siwalan_opensees.csv", [](std::string& l) {
    if (l.rfind("9,", 0) == 0 && l.find("L6 to L7") != std::string::npos) l = "23" + l.substr(1);
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "storey_index 23 is not a storey");
}

TEST_F(DamagedData, MalformedNumberNamesFileLineAndColumn) {
  rewrite("floor_masses_and_heights.csv", [](std::string& l) {
    if (l.rfind("5,L4,", 0) == 0) l = "5,L4,3.9624,20.7264,551640,abc";
    return true;
  });
  const std::string m = error_of_build();
  EXPECT_CONTAINS(m, "floor_masses_and_heights.csv' line 6");
  EXPECT_CONTAINS(m, "seismic_mass_per_NS_frame_kg");
  EXPECT_CONTAINS(m, "'abc' is not a finite number");
}

TEST_F(DamagedData, WrongFieldCountAndUnterminatedQuote) {
  rewrite("floor_masses_and_heights.csv", [](std::string& l) {
    if (l.rfind("3,L2,", 0) == 0) l += ",42";
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "line 4: 7 fields, the header has 6");
  SetUp();
  rewrite("box_columns_15x15_computed.csv", [](std::string& l) {
    if (l.rfind("BOX15X15X1.00", 0) == 0) l = l.substr(0, l.size() - 1);  // drop the closing quote
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "unterminated quoted field");
}

TEST_F(DamagedData, InconsistentHeights) {
  rewrite("floor_masses_and_heights.csv", [](std::string& l) {
    if (l.rfind("10,L9,", 0) == 0) l = "10,L9,3.9624,41.0,551640,275820";
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "is not the sum of the storey heights");
  SetUp();
  rewrite("member_sections_by_storey_siwalan_opensees.csv", [](std::string& l) {
    if (l.rfind("12,", 0) == 0) l.replace(l.find("3.9624"), 6, "4.2000");
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "storey_height_m 4.2000 differs from the height of storey 12");
}

TEST_F(DamagedData, UnknownSectionAndMissingFile) {
  rewrite("member_sections_by_storey_siwalan_opensees.csv", [](std::string& l) {
    const auto p = l.find("W24X279");
    if (p != std::string::npos) l.replace(p, 7, "W24X999");
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "section 'W24X999' is in neither");
  SetUp();
  fs::remove(dir_ / "box_columns_15x15_computed.csv");
  EXPECT_CONTAINS(error_of_build(), "box_columns_15x15_computed.csv' cannot be opened");
  EXPECT_THROW(build_benchmark20_frame((dir_ / "no_such_dir").string()), adastab::InvalidArgument);
}

TEST_F(DamagedData, MissingColumnAndNoGroundLevel) {
  rewrite("floor_masses_and_heights.csv", [](std::string& l) {
    const auto p = l.find("seismic_mass_per_NS_frame_kg");
    if (p != std::string::npos) l.replace(p, 28, "mass_kg");
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "has no column 'seismic_mass_per_NS_frame_kg'");
  SetUp();
  rewrite("floor_masses_and_heights.csv", [](std::string& l) {
    const auto p = l.find("Ground (L1)");
    if (p != std::string::npos) l.replace(p, 11, "L1");
    return true;
  });
  EXPECT_CONTAINS(error_of_build(), "no level named 'Ground...'");
}

TEST(Benchmark20, RejectsBadOptions) {
  Benchmark20Options o;
  o.elements_per_member = 0;
  EXPECT_THROW(build_benchmark20_frame(kData, o), adastab::InvalidArgument);
  o = Benchmark20Options{};
  o.elastic_modulus = -1;
  EXPECT_THROW(build_benchmark20_frame(kData, o), adastab::InvalidArgument);
  o = Benchmark20Options{};
  o.steel_density = std::nan("");
  EXPECT_THROW(build_benchmark20_frame(kData, o), adastab::InvalidArgument);
  o = Benchmark20Options{};
  o.poisson_ratio = 0.5;
  EXPECT_THROW(build_benchmark20_frame(kData, o), adastab::InvalidArgument);
  o = Benchmark20Options{};
  o.bay_width = 0;
  EXPECT_THROW(build_benchmark20_frame(kData, o), adastab::InvalidArgument);
}

}  // namespace
