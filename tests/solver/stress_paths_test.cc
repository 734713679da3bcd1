// Stress paths: arc-length spacing, point location, and principal / maximum shear stress of a
// homogeneous stress state, against values computed here by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kolsky/data/error.h"
#include "kolsky/solver/stress_paths.h"
#include "solver_test_util.h"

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

}  // namespace
}  // namespace kolsky::solver
