// Stress paths: arc-length spacing, point location, and principal / maximum shear stress of a
// homogeneous stress state, against values computed here by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/stress_paths.h"
#include "solver_test_util.h"
#include "test_support.h"

namespace kolsky::solver {
namespace {

constexpr double kGeometryTolerance = 1e-12;  // m
constexpr double kStressTolerance = 1e-6;     // relative; float kernel coefficients not used

TEST(StressPaths, PointsAreEvenlySpacedByArcLengthAcrossCorners) {
  const auto p = points_along({{0.0, 0.0}, {3.0, 0.0}, {3.0, 4.0}}, 8);
  ASSERT_EQ(p.size(), 8u);
  const double ex[8] = {0, 1, 2, 3, 3, 3, 3, 3}, ey[8] = {0, 0, 0, 0, 1, 2, 3, 4};
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(p[k].x, ex[k], kGeometryTolerance) << k;
    EXPECT_NEAR(p[k].y, ey[k], kGeometryTolerance) << k;
  }
  EXPECT_THROW(points_along({{0.0, 0.0}}, 5), data::InputError);
  EXPECT_THROW(points_along({{0.0, 0.0}, {0.0, 0.0}}, 5), data::InputError);
  EXPECT_THROW(points_along({{0.0, 0.0}, {1.0, 0.0}}, 1), data::InputError);
}

TEST(StressPaths, SlotFacePathRunsAbreastOfTheTips) {
  data::SlotFlaw slot;
  slot.centre_m = {0.01, 0.0};
  slot.length_m = 0.015;
  slot.width_m = 0.001;
  slot.angle_rad = 0.5 * std::acos(-1.0);  // along y
  const auto line = slot_face_polyline(slot, +1, 0.0005);
  ASSERT_EQ(line.size(), 2u);
  // normal (-sin a, cos a) = (-1, 0): offset 1 mm toward -x.
  EXPECT_NEAR(line[0].x, 0.009, kGeometryTolerance);
  EXPECT_NEAR(line[0].y, -0.0075, kGeometryTolerance);
  EXPECT_NEAR(line[1].x, 0.009, kGeometryTolerance);
  EXPECT_NEAR(line[1].y, 0.0075, kGeometryTolerance);
}

TEST(StressPaths, HomogeneousStressGivesHandPrincipalAndShearValues) {
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(2e-3);
  const Mesh mesh = mesh_specimen(testing::rectangle(0.02, 0.01, 0.01), ms);
  const Model model = build_model(mesh, mat, ms, 0.01);
  // sigma = (30, -10, 15) MPa: mean 10, R = sqrt(20^2 + 15^2) = 25 -> sigma_1 = 35, tau = 25.
  const double sx = 30e6, sy = -10e6, sq = 15e6;
  const double E = mat.youngs_modulus_Pa, nu = mat.poisson_ratio;
  const double exx = (sx - nu * sy) / E, eyy = (sy - nu * sx) / E;
  const double gxy = sq * 2.0 * (1.0 + nu) / E;
  std::vector<double> ux(model.num_nodes()), uy(model.num_nodes());
  for (int n = 0; n < model.num_nodes(); ++n) {
    ux[n] = exx * model.x0[n] + 0.5 * gxy * model.y0[n];
    uy[n] = eyy * model.y0[n] + 0.5 * gxy * model.x0[n];
  }
  std::vector<double> sxx(model.num_blocks), syy(model.num_blocks), sxy(model.num_blocks);
  block_stresses(model, ux.data(), uy.data(), sxx.data(), syy.data(), sxy.data());
  const StressPath path =
      locate_path(model, "diagonal", points_along({{-0.009, -0.004}, {0.009, 0.004}}, 11));
  ASSERT_EQ(path.block.size(), 11u);
  const PathSample s = sample_path(path, sxx.data(), syy.data(), sxy.data());
  for (int k = 0; k < 11; ++k) {
    EXPECT_NEAR(s.max_principal_Pa[k], 35e6, kStressTolerance * 35e6) << k;
    EXPECT_NEAR(s.max_shear_Pa[k], 25e6, kStressTolerance * 25e6) << k;
  }
}

TEST(StressPaths, EachPointIsLocatedInTheBlockThatContainsIt) {
  const data::MeshSettings ms = testing::mesh_settings(2e-3);
  const Mesh mesh = mesh_specimen(testing::rectangle(0.02, 0.01, 0.01), ms);
  const Model model = build_model(mesh, testing::granite(), ms, 0.01);
  std::vector<data::Point2> centroids;
  for (int b = 0; b < model.num_blocks; b += 7) {
    const int n = 3 * b;
    centroids.push_back({(model.x0[n] + model.x0[n + 1] + model.x0[n + 2]) / 3.0,
                         (model.y0[n] + model.y0[n + 1] + model.y0[n + 2]) / 3.0});
  }
  const StressPath path = locate_path(model, "centroids", centroids);
  for (std::size_t k = 0; k < centroids.size(); ++k)
    EXPECT_EQ(path.block[k], 7 * static_cast<int>(k));
  // A point outside the specimen falls back on the nearest block.
  const StressPath outside = locate_path(model, "outside", {{0.02, 0.0}});
  EXPECT_GE(outside.block[0], 0);
  const int n = 3 * outside.block[0];
  EXPECT_GT((model.x0[n] + model.x0[n + 1] + model.x0[n + 2]) / 3.0, 0.007);
}

// A frame whose blocks carry the homogeneous plane stress (sx, sy, sq), through the
// displacement field of that stress: the block stresses come from the model's kinematics.
Frame homogeneous_frame(const Model& model, const data::Material& mat, double time_s, double sx,
                        double sy, double sq) {
  const double E = mat.youngs_modulus_Pa, nu = mat.poisson_ratio;
  const double exx = (sx - nu * sy) / E, eyy = (sy - nu * sx) / E;
  const double gxy = sq * 2.0 * (1.0 + nu) / E;
  Frame f;
  f.requested_time_s = time_s;
  f.time_s = time_s;
  f.ux.resize(model.num_nodes());
  f.uy.resize(model.num_nodes());
  for (int n = 0; n < model.num_nodes(); ++n) {
    f.ux[n] = exx * model.x0[n] + 0.5 * gxy * model.y0[n];
    f.uy[n] = eyy * model.y0[n] + 0.5 * gxy * model.x0[n];
  }
  f.sxx.resize(model.num_blocks);
  f.syy.resize(model.num_blocks);
  f.sxy.resize(model.num_blocks);
  block_stresses(model, f.ux.data(), f.uy.data(), f.sxx.data(), f.syy.data(), f.sxy.data());
  return f;
}

// Stress states by hand (Pa): (sx, sy, sxy) -> sigma_1 = mean + R, tau_max = R.
struct HandState {
  double sx, sy, sq, sigma1, tau;
};
// (30, -10, 15) MPa: mean 10, R 25. (-40, -40, 0): equal biaxial compression, sigma_1 = -40,
// R = 0. (0, 20, -20): mean 10, R = sqrt(10^2 + 20^2) = sqrt(500).
const HandState kStates[3] = {
    {30e6, -10e6, 15e6, 35e6, 25e6},
    {-40e6, -40e6, 0.0, -40e6, 0.0},
    {0.0, 20e6, -20e6, 10e6 + std::sqrt(500.0) * 1e6, std::sqrt(500.0) * 1e6}};
constexpr double kAbsoluteStressTolerance = 1.0;  // Pa, for the zero shear of the second state
constexpr double kCsvTolerance = 1e-6;            // MPa, CSV written with 10 digits

struct Fixture {
  data::Material mat = testing::granite();
  data::MeshSettings ms = testing::mesh_settings(2e-3);
  data::Specimen specimen = testing::rectangle(0.02, 0.01, 0.01);
  Mesh mesh = mesh_specimen(specimen, ms);
  Model model = build_model(mesh, mat, ms, 0.01);
  std::vector<Frame> frames;
  Fixture() {
    for (int k = 0; k < 3; ++k) {
      const auto& h = kStates[k];
      frames.push_back(homogeneous_frame(model, mat, 2e-6 * k, h.sx, h.sy, h.sq));
    }
  }
  std::vector<StressPathSeries> sample() const {
    data::StressPathSpec line;
    line.name = "vee";
    line.polyline_m = {{-0.008, -0.004}, {0.0, 0.004}, {0.008, -0.004}};
    line.count = 7;
    data::StressPathSpec axis;
    axis.name = "axis";
    axis.polyline_m = {{-0.009, 0.0}, {0.009, 0.0}};
    axis.count = 11;
    return scenario_stress_paths({line, axis}, specimen, model, frames);
  }
};

TEST(StressPaths, EveryFrameIsSampledWithTheHandValues) {
  const Fixture fx;
  const auto series = fx.sample();
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].num_points(), 7);
  EXPECT_EQ(series[1].num_points(), 11);
  EXPECT_NEAR(series[0].points[3].x, 0.0, kGeometryTolerance);  // the corner, mid-way
  EXPECT_NEAR(series[0].points[3].y, 0.004, kGeometryTolerance);
  for (const auto& s : series) {
    ASSERT_EQ(s.num_frames(), 3);
    for (int f = 0; f < 3; ++f) {
      EXPECT_DOUBLE_EQ(s.frame_time_s[f], 2e-6 * f);
      const double tol1 = kStressTolerance * std::abs(kStates[f].sigma1);
      const double tol2 =
          std::max(kAbsoluteStressTolerance, kStressTolerance * std::abs(kStates[f].tau));
      for (int k = 0; k < s.num_points(); ++k) {
        EXPECT_NEAR(s.max_principal(f, k), kStates[f].sigma1, tol1) << s.name << " " << f << k;
        EXPECT_NEAR(s.max_shear(f, k), kStates[f].tau, tol2) << s.name << " " << f << k;
      }
    }
  }
}

TEST(StressPaths, CaseFileAndCsvFollowTheSchema) {
  const Fixture fx;
  const auto series = fx.sample();
  kolsky::testing::ScratchDir dir("stress-paths");
  const auto case_path = dir / "case.h5";
  write_mesh_case(case_path, fx.mesh, fx.model);
  write_stress_paths_case(case_path, series);
  data::CaseReader reader(case_path);
  EXPECT_TRUE(reader.exists("/simulation/mesh/nodes"));  // the rest of /simulation is kept
  for (const auto& s : series) {
    const std::string g = "/simulation/stress_paths/" + s.name + "/";
    const auto points = reader.read_matrix(g + "points_m");
    const auto times = reader.read_vector(g + "frame_time_s");
    const auto principal = reader.read_matrix(g + "max_principal_stress_Pa");
    const auto shear = reader.read_matrix(g + "max_shear_stress_Pa");
    EXPECT_EQ(reader.unit(g + "points_m"), "m");
    EXPECT_EQ(reader.unit(g + "frame_time_s"), "s");
    EXPECT_EQ(reader.unit(g + "max_principal_stress_Pa"), "Pa");
    EXPECT_EQ(reader.unit(g + "max_shear_stress_Pa"), "Pa");
    ASSERT_EQ(points.rows(), s.num_points());
    ASSERT_EQ(points.cols(), 2);
    ASSERT_EQ(times.size(), 3u);
    ASSERT_EQ(principal.rows(), 3);
    ASSERT_EQ(principal.cols(), s.num_points());
    ASSERT_EQ(shear.rows(), 3);
    ASSERT_EQ(shear.cols(), s.num_points());
    for (int f = 0; f < 3; ++f) {
      for (int k = 0; k < s.num_points(); ++k) {
        EXPECT_NEAR(
            principal(f, k), kStates[f].sigma1,
            std::max(kAbsoluteStressTolerance, kStressTolerance * std::abs(kStates[f].sigma1)));
        EXPECT_NEAR(shear(f, k), kStates[f].tau,
                    std::max(kAbsoluteStressTolerance, kStressTolerance * kStates[f].tau));
      }
    }
    EXPECT_NEAR(points(0, 0), s.points[0].x, kGeometryTolerance);
  }

  const auto files = write_stress_paths_csv(dir / "paths", series);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "vee.csv");
  std::ifstream in(files[0]);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "time_s,point,x_mm,y_mm,max_principal_MPa,max_shear_MPa");
  int rows = 0;
  for (std::string row; std::getline(in, row); ++rows) {
    std::istringstream cells(row);
    double t, point, x, y, s1, tau;
    char c;
    ASSERT_TRUE(cells >> t >> c >> point >> c >> x >> c >> y >> c >> s1 >> c >> tau) << row;
    const int f = rows / 7, k = rows % 7;
    EXPECT_NEAR(t, 2e-6 * f, 1e-15);
    EXPECT_EQ(point, k + 1);
    EXPECT_NEAR(x, series[0].points[k].x * 1e3, kCsvTolerance);
    EXPECT_NEAR(s1, kStates[f].sigma1 * 1e-6, kCsvTolerance + kStressTolerance * 40.0);
    EXPECT_NEAR(tau, kStates[f].tau * 1e-6, kCsvTolerance + kStressTolerance * 25.0);
  }
  EXPECT_EQ(rows, 3 * 7);
}

TEST(StressPaths, FlawPathRunsTipToTipWithItsOffset) {
  data::Specimen specimen = testing::disc(0.075, 0.025);
  data::SlotFlaw slot;
  slot.name = "inclined_flaw";
  slot.centre_m = {0.018, 0.0};
  slot.length_m = 0.015;
  slot.width_m = 0.001;
  slot.angle_rad = std::acos(-1.0) / 3.0;  // 60 deg
  specimen.flaws.push_back(slot);
  data::StressPathSpec spec;
  spec.name = "inclined";
  spec.from_flaw = "inclined_flaw";
  spec.offset_m = 0.001;
  spec.count = 11;
  const auto p = stress_path_points(spec, specimen);
  ASSERT_EQ(p.size(), 11u);
  // Tip 1 at centre - 7.5 mm (cos 60, sin 60), shifted 1 mm along (-sin 60, cos 60).
  const double c = 0.5, s = std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(p[0].x, 0.018 - 0.0075 * c - 0.001 * s, kGeometryTolerance);
  EXPECT_NEAR(p[0].y, -0.0075 * s + 0.001 * c, kGeometryTolerance);
  EXPECT_NEAR(p[10].x, 0.018 + 0.0075 * c - 0.001 * s, kGeometryTolerance);
  EXPECT_NEAR(p[10].y, 0.0075 * s + 0.001 * c, kGeometryTolerance);
  EXPECT_NEAR(std::hypot(p[5].x - (0.018 - 0.001 * s), p[5].y - 0.001 * c), 0.0,
              kGeometryTolerance);  // Point 6 abreast of the centre
  spec.from_flaw = "no_such_flaw";
  EXPECT_THROW(stress_path_points(spec, specimen), data::InputError);
}

// A synthetic path history with a known answer: 11 points, frames every 2 us from 0 to 10 us.
// Up to 4 us the sigma_1 profile is a bump 10 MPa * (f + 1) high at Point 5 and tau_max a bump
// 4 MPa * (f + 1) at Point 1; from 6 us on (after a "crack") sigma_1 jumps to 90 MPa at Point 9
// and tau_max to 70 MPa at Point 11. Baseline 1 MPa everywhere else.
StressPathSeries synthetic_history() {
  StressPathSeries s;
  s.name = "synthetic";
  for (int k = 0; k < 11; ++k) s.points.push_back({1e-3 * k, 0.0});
  s.block.assign(11, 0);
  for (int f = 0; f < 6; ++f) {
    s.frame_time_s.push_back(2e-6 * f);
    for (int k = 0; k < 11; ++k) {
      const int point = k + 1;
      double principal = 1e6, shear = 1e6;
      if (f <= 2) {
        if (point == 5) principal = 10e6 * (f + 1);
        if (point == 1) shear = 4e6 * (f + 1);
      } else {
        if (point == 9) principal = 90e6;
        if (point == 11) shear = 70e6;
      }
      s.max_principal_Pa.push_back(principal);
      s.max_shear_Pa.push_back(shear);
    }
  }
  return s;
}

TEST(StressPaths, PeakBeforeATimeTakesOnlyTheEarlierFramesAndSaysWhereItSits) {
  const StressPathSeries s = synthetic_history();
  const StressPathPeak all = stress_path_peak(s, std::numeric_limits<double>::infinity());
  EXPECT_EQ(all.frames, 6);
  EXPECT_DOUBLE_EQ(all.max_principal_Pa, 90e6);
  EXPECT_EQ(all.principal_point, 9);
  EXPECT_DOUBLE_EQ(all.principal_time_s, 6e-6);  // the first of the equal frames
  EXPECT_DOUBLE_EQ(all.max_shear_Pa, 70e6);
  EXPECT_EQ(all.shear_point, 11);
  EXPECT_DOUBLE_EQ(all.shear_time_s, 6e-6);
  // Before 5 us: frames 0, 2 and 4 us; the peaks of the bump at 4 us.
  const StressPathPeak pre = stress_path_peak(s, 5e-6);
  EXPECT_EQ(pre.frames, 3);
  EXPECT_DOUBLE_EQ(pre.max_principal_Pa, 30e6);
  EXPECT_EQ(pre.principal_point, 5);
  EXPECT_DOUBLE_EQ(pre.principal_time_s, 4e-6);
  EXPECT_DOUBLE_EQ(pre.max_shear_Pa, 12e6);
  EXPECT_EQ(pre.shear_point, 1);
  EXPECT_DOUBLE_EQ(pre.shear_time_s, 4e-6);
  // "Before" is strict: a window ending at 4 us holds the frames at 0 and 2 us only.
  const StressPathPeak strict = stress_path_peak(s, 4e-6);
  EXPECT_EQ(strict.frames, 2);
  EXPECT_DOUBLE_EQ(strict.max_principal_Pa, 20e6);
  EXPECT_DOUBLE_EQ(strict.principal_time_s, 2e-6);
  // No frame before t = 0: no peak.
  const StressPathPeak none = stress_path_peak(s, 0.0);
  EXPECT_EQ(none.frames, 0);
  EXPECT_EQ(none.principal_point, 0);
  EXPECT_TRUE(std::isnan(none.max_principal_Pa));
  EXPECT_TRUE(std::isnan(none.max_shear_Pa));
}

CrackEvent crack_at(double time_s, double x_m, double y_m) {
  CrackEvent c;
  c.time_s = time_s;
  c.x_m = x_m;
  c.y_m = y_m;
  c.mode = FractureMode::tension;
  return c;
}

TEST(StressPaths, FirstCrackNearThePathIsTheEarliestWithinTheDistance) {
  StressPathSeries s;  // a bent path: (0, 0) -> (10, 0) -> (10, 10) mm, as 3 points
  s.points = {{0.0, 0.0}, {0.01, 0.0}, {0.01, 0.01}};
  EXPECT_NEAR(distance_to_path(s, {0.005, 0.003}), 0.003, kGeometryTolerance);    // first leg
  EXPECT_NEAR(distance_to_path(s, {0.013, 0.004}), 0.003, kGeometryTolerance);    // second leg
  EXPECT_NEAR(distance_to_path(s, {-0.003, -0.004}), 0.005, kGeometryTolerance);  // past Point 1
  EXPECT_NEAR(distance_to_path(s, {0.012, -0.002}), std::sqrt(8e-6), kGeometryTolerance);
  // Cracks (not in time order): far at 1 us, 2.83 mm off the corner at 2 us, 1.9 mm off the
  // first leg at 3 us, on the path at 5 us.
  const std::vector<CrackEvent> cracks = {crack_at(5e-6, 0.01, 0.005), crack_at(1e-6, 0.03, 0.03),
                                          crack_at(3e-6, 0.004, -0.0019),
                                          crack_at(2e-6, 0.012, -0.002)};
  EXPECT_DOUBLE_EQ(first_crack_near_path(s, cracks, 0.0018), 5e-6);
  EXPECT_DOUBLE_EQ(first_crack_near_path(s, cracks, 0.002), 3e-6);
  EXPECT_DOUBLE_EQ(first_crack_near_path(s, cracks, 0.003), 2e-6);
  EXPECT_DOUBLE_EQ(first_crack_near_path(s, cracks, 0.1), 1e-6);
  EXPECT_TRUE(std::isinf(first_crack_near_path(s, {crack_at(1e-6, 0.03, 0.03)}, 0.002)));
}

TEST(StressPaths, FlawReachIsTheOffsetPlusTheSlotsHalfWidth) {
  data::Specimen specimen = testing::disc(0.075, 0.025);
  data::SlotFlaw slot;
  slot.name = "perpendicular_flaw";
  slot.centre_m = {-0.018, 0.0};
  slot.length_m = 0.015;
  slot.width_m = 0.001;
  slot.angle_rad = std::acos(-1.0) / 2.0;
  specimen.flaws.push_back(slot);
  data::StressPathSpec spec;
  spec.name = "perpendicular";
  spec.from_flaw = "perpendicular_flaw";
  spec.offset_m = -0.001;
  EXPECT_NEAR(stress_path_flaw_reach_m(spec, specimen), 0.0015, kGeometryTolerance);
  data::StressPathSpec line;
  line.name = "line";
  line.polyline_m = {{0.0, 0.0}, {0.01, 0.0}};
  EXPECT_EQ(stress_path_flaw_reach_m(line, specimen), 0.0);
  spec.from_flaw = "no_such_flaw";
  EXPECT_THROW(stress_path_flaw_reach_m(spec, specimen), data::InputError);
}

}  // namespace
}  // namespace kolsky::solver
