// `kolsky dic`'s flag checks against the sequence (pipelines/src/dic_flags.h): decreasing frame
// times, a non-positive frame rate, a seed outside the image, PNG frames beyond the sequence, a
// missing output folder, all refused before any frame is correlated; and a uniform image
// reports no_texture (not not_reached) at every point.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "dic_test_util.h"
#include "kolsky/dic/correlate.h"
#include "test_support.h"

namespace kolsky::dic {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;

class DicFlags : public ::testing::Test {
 protected:
  void SetUp() override {
    const SpecklePattern pattern(testing::test_speckle(64));
    RenderOptions r;
    r.width_px = r.height_px = 64;
    r.supersampling = 1;
    cv::imwrite((dir_ / "ref.tif").string(), render_speckle(pattern, r));
    for (int f = 1; f <= 2; ++f) {
      cv::imwrite((dir_ / cv::format("f_%04d.tif", f)).string(),
                  render_speckle(pattern, r, fields::translation(0.3 * f, 0.0)));
    }
  }
  kolsky::testing::CommandResult dic(const std::string& extra) {
    const std::string d = dir_.path().string();
    return kolsky::testing::run_kolsky("dic --reference " + d + "/ref.tif --frames '" + d +
                                       "/f_%04d.tif' --subset-radius 8 --spacing 8 --out " + d +
                                       "/c.h5 " + extra);
  }
  void expect_refused(const std::string& extra, const std::string& message) {
    const auto r = dic(extra);
    EXPECT_EQ(r.exit_code, 2) << extra << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << extra;
    EXPECT_THAT(r.output, Not(HasSubstr("frame 1/2"))) << "refused only after correlating";
    EXPECT_FALSE(std::filesystem::exists(dir_ / "c.h5")) << extra;
  }
  kolsky::testing::ScratchDir dir_{"dic-flags"};
};

TEST_F(DicFlags, BadFlagsAreRefusedBeforeAnyFrame) {
  kolsky::testing::write_text_file(dir_ / "times.txt", "time_s\n0\n2e-6\n1e-6\n");
  expect_refused("--frame-times " + (dir_ / "times.txt").string(),
                 "key '--frame-times': frame times must increase: time 3 (1e-06 s) is not after "
                 "time 2 (2e-06 s)");
  expect_refused("--frame-rate-Hz 0", "key '--frame-rate-Hz': must be a positive frame rate");
  expect_refused("--frame-rate-Hz -5", "(got -5)");
  expect_refused("--seed 100 10", "key '--seed': seed (100, 10) px lies outside the 64 x 64 px");
  expect_refused("--png-frames 3",
                 "key '--png-frames': frame 3 is not in the sequence (frames 1 "
                 "to 2)");
  const auto r = kolsky::testing::run_kolsky("dic --reference " + (dir_ / "ref.tif").string() +
                                             " --frames " + (dir_ / "f_0001.tif").string() +
                                             " --out " + (dir_ / "no" / "c.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--out'"));
}

TEST(DicTexture, AUniformImageIsNoTextureNotNotReached) {
  const cv::Mat flat(48, 48, CV_8U, cv::Scalar(128));
  Options o;
  o.subset_radius_px = 8;
  o.spacing_px = 6;
  const Correlator c(flat, whole_frame_roi(48, 48), o);
  const FrameResult r = c.correlate(flat);
  ASSERT_GT(r.field.status.size(), 0u);
  for (const PointStatus s : r.field.status) EXPECT_EQ(s, PointStatus::no_texture);
  EXPECT_THAT(r.summary.message, HasSubstr("no_texture"));
  EXPECT_THAT(r.summary.message, Not(HasSubstr("not_reached")));
}

}  // namespace
}  // namespace kolsky::dic
