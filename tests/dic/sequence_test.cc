// A 30-frame sequence with strain growing to 10 % and a rotation (issue 6): tracking holds
// through reference updating; the accumulated error is reported.
#include "kolsky/dic/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

constexpr double kMaxRmsErrorPx = 0.05;      // accumulated over 30 frames and the updates
constexpr double kMaxStrainError = 2e-3;     // Green-Lagrange, mean over the valid points
constexpr double kMinTrackedFraction = 0.5;  // of the points still inside the frame

TEST(Sequence, GrowingStrainAndRotationThroughReferenceUpdates) {
  const int size = 160, frames = 30;
  const double c = 0.5 * (size - 1);
  const SpecklePattern pattern(testing::test_speckle(size));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 2;
  r.noise_std = 0.01;
  r.bit_depth = 10;
  const cv::Mat reference = render_speckle(pattern, r);
  SequenceOptions so;
  so.correlation.subset_radius_px = 12;
  so.correlation.spacing_px = 8;
  so.correlation.num_threads = 2;
  so.strain.radius_grid_points = 3;
  so.update_below_valid_ratio = 0.97;
  SequenceAnalysis seq(reference, whole_frame_roi(size, size), so);
  const Grid& grid = seq.grid();
  double worst_rms = 0.0;
  for (int f = 1; f <= frames; ++f) {
    const double s = static_cast<double>(f) / frames;
    const double exx = 0.10 * s, eyy = -0.03 * s, angle = 0.10 * s;  // rad
    // F = R (I + E): grad u = F - I.
    const double ca = std::cos(angle), sa = std::sin(angle);
    const double f11 = ca * (1 + exx), f12 = -sa * (1 + eyy), f21 = sa * (1 + exx),
                 f22 = ca * (1 + eyy);
    r.noise_seed = 1000 + f;
    const cv::Mat frame =
        render_speckle(pattern, r, fields::linear(f11 - 1, f12, f21, f22 - 1, c, c));
    const FrameOutput out = seq.add(frame);
    double sum2 = 0.0, sexx = 0.0;
    int n = 0, inside = 0, nstrain = 0;
    for (std::size_t k = 0; k < grid.size(); ++k) {
      const double X = grid.x_px[k] - c, Y = grid.y_px[k] - c;
      const double ux = (f11 - 1) * X + f12 * Y, uy = f21 * X + (f22 - 1) * Y;
      const double x = grid.x_px[k] + ux, y = grid.y_px[k] + uy;
      const double margin = so.correlation.subset_radius_px * 1.2 + 2;
      const bool in_frame =
          x > margin && y > margin && x < size - 1 - margin && y < size - 1 - margin;
      inside += in_frame;
      if (!out.point[k]) continue;
      EXPECT_EQ(out.status[k], PointStatus::valid);
      const double e2 = std::pow(out.point[k]->u - ux, 2) + std::pow(out.point[k]->v - uy, 2);
      sum2 += e2;
      n += in_frame;
      if (out.strains.green_lagrange[k]) {
        sexx += out.strains.green_lagrange[k]->xx;
        ++nstrain;
      }
    }
    const double rms = std::sqrt(sum2 / std::max<int>(1, static_cast<int>(out.valid_count())));
    worst_rms = std::max(worst_rms, rms);
    // Green-Lagrange E_xx of F = R (I + E): ((1 + exx)^2 - 1) / 2.
    const double gxx = 0.5 * ((1 + exx) * (1 + exx) - 1.0);
    const double mean_exx = nstrain ? sexx / nstrain : 0.0;
    std::printf(
        "frame %2d: reference %2d%s, %3zu valid (%d in frame), rms error %.4f px, "
        "Exx %.5f (exact %.5f)\n",
        f, out.reference_frame, out.reference_updated ? " (updated)" : "", out.valid_count(),
        inside, rms, mean_exx, gxx);
    EXPECT_LT(rms, kMaxRmsErrorPx) << "frame " << f;
    EXPECT_GE(n, kMinTrackedFraction * inside) << "frame " << f;
    ASSERT_GT(nstrain, 0);
    EXPECT_NEAR(mean_exx, gxx, kMaxStrainError) << "frame " << f;
  }
  std::printf("reference updates: %d, worst rms error %.4f px\n", seq.reference_updates(),
              worst_rms);
  EXPECT_GT(seq.reference_updates(), 0);
}

}  // namespace
}  // namespace kolsky::dic
