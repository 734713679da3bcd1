// The real speckle sequence ../shared/data/real/surepulse/dic-set1 (1920 x 1080 JPEG stored as
// RGB; a dog-bone tension specimen necking): runs end to end through colour conversion,
// reference updating and strains; the tracked fraction per frame is printed (and shown in
// docs/validation.md). Every twentieth frame, cropped to the specimen's travel, coarse
// grid, to stay fast.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "kolsky/dic/images.h"
#include "kolsky/dic/sequence.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;

// Of the grid, in every frame: points that converged, valid or `imprecise` (half subsets at the
// ROI's edge on these JPEG frames, whose predicted displacement sd exceeds twice the frame's).
constexpr double kMinTrackedFraction = 0.8;
// The imprecise points are the exception, not the field.
constexpr double kMaxImpreciseFraction = 0.15;

TEST(RealData, SurepulseSet1RunsEndToEnd) {
  const fs::path dir = fs::path(KOLSKY_SHARED_DATA_DIR) / "real/surepulse/dic-set1";
  if (!fs::exists(dir)) GTEST_SKIP() << "no " << dir;
  auto frames = sequence_from_glob((dir / "*.jpeg").string());
  ASSERT_GT(frames.size(), 90u);
  std::vector<std::string> warnings;
  const cv::Mat full = read_frame(frames[0], &warnings);
  ASSERT_EQ(full.cols, 1920);
  ASSERT_EQ(full.rows, 1080);
  const cv::Rect crop(300, 300, 1400, 560);
  const cv::Mat reference = full(crop).clone();
  EXPECT_EQ(warnings.size(), 1u);  // stored as RGB: converted to grey with a warning
  // The gauge section of the dog-bone in the first frame.
  cv::Mat mask(reference.size(), CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(680 - crop.x, 440 - crop.y, 700, 260), cv::Scalar(255), cv::FILLED);
  SequenceOptions so;
  so.correlation.subset_radius_px = 20;
  so.correlation.spacing_px = 20;
  so.correlation.num_threads = 2;
  so.strain.radius_grid_points = 2;
  SequenceAnalysis seq(reference, make_roi(mask), so);
  const std::size_t n = seq.grid().size();
  for (std::size_t f = 20; f < frames.size(); f += 20) {
    const FrameOutput out = seq.add(read_frame(frames[f], nullptr)(crop).clone());
    double mean_u = 0.0, mean_exx = 0.0;
    int ns = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (out.point[k]) mean_u += out.point[k]->u;
      if (out.strains.green_lagrange[k]) {
        mean_exx += out.strains.green_lagrange[k]->xx;
        ++ns;
      }
    }
    const int imprecise = out.summary.status_counts[static_cast<int>(PointStatus::imprecise)];
    const double fraction = static_cast<double>(out.valid_count() + imprecise) / n;
    std::printf("%s: %.1f %% tracked, reference frame %d%s, mean u %.2f px, mean Exx %.4f\n",
                frames[f].path.filename().c_str(), 100.0 * fraction, out.reference_frame,
                out.reference_updated ? " (updated)" : "",
                out.valid_count() ? mean_u / out.valid_count() : 0.0, ns ? mean_exx / ns : 0.0);
    std::printf("  %s\n", out.summary.message.c_str());
    EXPECT_GE(fraction, kMinTrackedFraction) << frames[f].name();
    EXPECT_LE(static_cast<double>(imprecise) / n, kMaxImpreciseFraction) << frames[f].name();
  }
}

}  // namespace
}  // namespace kolsky::dic
