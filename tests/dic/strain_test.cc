// Strains: the tensors against hand values, the plane fit on exact linear fields, and the
// whole chain on rendered homogeneous strains of 0.1 % to 5 % (issue 6: error below 1e-4
// absolute or 2 % relative).
#include "kolsky/dic/strain.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

TEST(StrainTensors, MatchHandValues) {
  // Uniaxial stretch lambda = 1.1: E = (lambda^2 - 1)/2 = 0.105, e = (1 - 1/lambda^2)/2.
  const DisplacementGradient g{0.1, 0.0, 0.0, 0.0};
  EXPECT_NEAR(green_lagrange(g).xx, 0.105, 1e-15);
  EXPECT_NEAR(eulerian_almansi(g).xx, 0.5 * (1.0 - 1.0 / 1.21), 1e-15);
  EXPECT_NEAR(green_lagrange(g).yy, 0.0, 1e-15);
  // Rigid rotation: no strain in either measure.
  const double a = 0.3;
  const DisplacementGradient r{std::cos(a) - 1.0, -std::sin(a), std::sin(a), std::cos(a) - 1.0};
  for (const StrainTensor& s : {green_lagrange(r), eulerian_almansi(r)}) {
    EXPECT_NEAR(s.xx, 0.0, 1e-15);
    EXPECT_NEAR(s.yy, 0.0, 1e-15);
    EXPECT_NEAR(s.xy, 0.0, 1e-15);
  }
  // Simple shear gamma: E_xy = gamma / 2, E_yy = gamma^2 / 2.
  const DisplacementGradient s{0.0, 0.2, 0.0, 0.0};
  EXPECT_NEAR(green_lagrange(s).xy, 0.1, 1e-15);
  EXPECT_NEAR(green_lagrange(s).yy, 0.02, 1e-15);
}

TEST(StrainFit, RecoversLinearFieldAndSkipsGaps) {
  const Roi roi = whole_frame_roi(60, 60);
  const Grid grid = make_grid(roi, 3);
  std::vector<std::optional<Displacement>> d(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    d[k] = Displacement{0.01 * grid.x_px[k] - 0.004 * grid.y_px[k] + 2.0,
                        0.003 * grid.x_px[k] + 0.02 * grid.y_px[k]};
  }
  d[5].reset();
  StrainOptions o;
  o.radius_grid_points = 3;
  const StrainField f = compute_strains(grid, d, o);
  EXPECT_FALSE(f.gradient[5].has_value());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (!d[k]) continue;
    ASSERT_TRUE(f.gradient[k].has_value());
    EXPECT_NEAR(f.gradient[k]->ux, 0.01, 1e-12);
    EXPECT_NEAR(f.gradient[k]->uy, -0.004, 1e-12);
    EXPECT_NEAR(f.gradient[k]->vx, 0.003, 1e-12);
    EXPECT_NEAR(f.gradient[k]->vy, 0.02, 1e-12);
  }
}

TEST(StrainFit, WindowDoesNotReachAcrossAnInvalidBand) {
  // Two halves with different strains, separated by a band of invalid points.
  const Grid grid = make_grid(whole_frame_roi(61, 31), 3);
  std::vector<std::optional<Displacement>> d(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const int x = grid.x_px[k];
    if (x >= 27 && x <= 33) continue;
    d[k] = Displacement{x < 30 ? 0.01 * x : 0.03 * x + 5.0, 0.0};
  }
  StrainOptions o;
  o.radius_grid_points = 4;
  const StrainField f = compute_strains(grid, d, o);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (!f.gradient[k]) continue;
    EXPECT_NEAR(f.gradient[k]->ux, grid.x_px[k] < 30 ? 0.01 : 0.03, 1e-12) << grid.x_px[k];
  }
}

constexpr double kStrainAbsTolerance = 1e-4;
constexpr double kStrainRelTolerance = 0.02;

TEST(HomogeneousStrain, RenderedStrainsMeasuredWithinTolerance) {
  const int size = 192;
  const SpecklePattern pattern(testing::test_speckle(size));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 3;
  r.noise_std = 0.005;
  r.bit_depth = 12;
  const cv::Mat reference = render_speckle(pattern, r);
  Options o;
  o.subset_radius_px = 15;
  o.spacing_px = 6;
  o.num_threads = 2;
  const Correlator correlator(reference, whole_frame_roi(size, size), o);
  StrainOptions so;
  so.radius_grid_points = 8;
  for (double e : {0.001, 0.01, 0.05}) {
    const double exx = e, eyy = -0.3 * e;
    r.noise_seed = static_cast<std::uint64_t>(e * 1e5);
    const cv::Mat deformed =
        render_speckle(pattern, r, fields::homogeneous_strain(exx, eyy, 0.0, 96.0, 96.0));
    const FrameResult result = correlator.correlate(deformed);
    std::vector<std::optional<Displacement>> d(correlator.grid().size());
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (result.field.solution[k]) {
        d[k] = Displacement{result.field.solution[k]->p.u, result.field.solution[k]->p.v};
      }
    }
    const StrainField f = compute_strains(correlator.grid(), d, so);
    const double gxx = exx + 0.5 * exx * exx, gyy = eyy + 0.5 * eyy * eyy;  // Green-Lagrange
    std::vector<double> err_xx, err_yy, err_xy;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (!f.green_lagrange[k]) continue;
      err_xx.push_back(f.green_lagrange[k]->xx - gxx);
      err_yy.push_back(f.green_lagrange[k]->yy - gyy);
      err_xy.push_back(f.green_lagrange[k]->xy);
    }
    const auto sx = testing::stats(err_xx), sy = testing::stats(err_yy),
               sxy = testing::stats(err_xy);
    std::printf(
        "strain %.3f: Exx error mean %+.2e std %.2e, Eyy %+.2e / %.2e, Exy %+.2e / %.2e"
        " (%d points)\n",
        e, sx.mean, sx.std, sy.mean, sy.std, sxy.mean, sxy.std, sx.n);
    ASSERT_GT(sx.n, 500);
    const double tol_xx = std::max(kStrainAbsTolerance, kStrainRelTolerance * std::abs(gxx));
    const double tol_yy = std::max(kStrainAbsTolerance, kStrainRelTolerance * std::abs(gyy));
    EXPECT_LT(std::abs(sx.mean), tol_xx) << e;
    EXPECT_LT(std::abs(sy.mean), tol_yy) << e;
    EXPECT_LT(std::abs(sxy.mean), kStrainAbsTolerance) << e;
    // Per-point scatter of the plane fit over the strain window, same bounds.
    EXPECT_LT(sx.std, tol_xx) << e;
    EXPECT_LT(sy.std, tol_yy) << e;
  }
}

}  // namespace
}  // namespace kolsky::dic
