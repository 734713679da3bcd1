// The DIC stage called from C++ (kolsky/pipelines/dic_stage.h) on generated frames: a speckle
// pattern rendered at exactly translated material points (dic/speckle.h, no image
// interpolation), so /dic must hold the known translation; its callbacks, interruption and bad
// options.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/case_io.h"
#include "kolsky/dic/speckle.h"
#include "kolsky/pipelines/dic_stage.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

constexpr double kU = 0.6, kV = -0.35;  // px per frame

// reference.tif and frame_1.tif, frame_2.tif: the pattern moved by k (kU, kV).
DicStageOptions generated(const testing::ScratchDir& dir) {
  dic::SpeckleOptions s;
  s.x_min_px = s.y_min_px = -16;
  s.x_max_px = s.y_max_px = 112;
  s.seed = 5;
  const dic::SpecklePattern pattern(s);
  dic::RenderOptions r;
  r.width_px = r.height_px = 96;
  r.bit_depth = 12;
  DicStageOptions o;
  for (int k = 0; k <= 2; ++k) {
    const cv::Mat image =
        dic::render_speckle(pattern, r, dic::fields::translation(k * kU, k * kV), 1);
    const fs::path path = dir / (k == 0 ? "reference.tif" : "frame_" + std::to_string(k) + ".tif");
    EXPECT_TRUE(cv::imwrite(path.string(), image));
    if (k == 0) {
      o.reference = path;
    } else {
      o.frames.push_back(path.string());
    }
  }
  o.subset_radius_px = 12;
  o.spacing_px = 8;
  o.num_threads = 1;
  o.frame_rate_Hz = 1e6;
  o.case_path = dir / "c.h5";
  return o;
}

TEST(DicStage, TheKnownTranslationLandsInDicThroughTheDicModule) {
  testing::ScratchDir dir("dic-stage");
  DicStageOptions o = generated(dir);
  std::vector<int> frames_seen;
  std::vector<std::string> log;
  o.on_frame = [&](const DicStageOptions::FrameDone& f) {
    frames_seen.push_back(f.number);
    EXPECT_EQ(f.total, 2);
    EXPECT_GT(f.tracked_percent, 50.0);
  };
  o.callbacks.log = [&](const std::string& line) { log.push_back(line); };
  const DicStageSummary s = dic_stage(o);
  ASSERT_EQ(s.termination, StageTermination::finished) << s.message;
  EXPECT_EQ(frames_seen, (std::vector<int>{1, 2}));
  EXPECT_EQ(s.frames_done, 2);
  EXPECT_FALSE(log.empty());
  EXPECT_TRUE(fs::exists(s.xdmf));

  const data::CaseReader reader(dir / "c.h5");
  EXPECT_EQ(reader.attribute_string("/dic", "termination"), "finished");
  const auto fields = dic::read_dic_fields(reader);
  ASSERT_TRUE(fields.has_value());
  ASSERT_EQ(fields->u_px.rows(), 2);
  EXPECT_NEAR(fields->frame_time_s[1], 2e-6, 1e-12);
  int compared = 0;
  for (Eigen::Index f = 0; f < 2; ++f) {
    for (Eigen::Index k = 0; k < fields->u_px.cols(); ++k) {
      if (!fields->valid(f, k)) continue;
      EXPECT_NEAR(fields->u_px(f, k), (f + 1) * kU, 0.05) << "frame " << f + 1 << " point " << k;
      EXPECT_NEAR(fields->v_px(f, k), (f + 1) * kV, 0.05) << "frame " << f + 1 << " point " << k;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20);
}

TEST(DicStage, InterruptedBeforeTheFirstFrameWritesNothing) {
  testing::ScratchDir dir("dic-stage-interrupt");
  DicStageOptions o = generated(dir);
  const std::atomic<bool> stop{true};
  o.callbacks.interrupt = &stop;
  const DicStageSummary s = dic_stage(o);
  EXPECT_EQ(s.termination, StageTermination::interrupted);
  EXPECT_EQ(s.frames_done, 0);
  EXPECT_FALSE(fs::exists(dir / "c.h5"));
}

TEST(DicStage, BadOptionsAreRefusedBeforeAnyFrame) {
  testing::ScratchDir dir("dic-stage-bad");
  DicStageOptions o = generated(dir);
  o.seed_px = {10};
  EXPECT_THROW(dic_stage(o), data::InputError);
  o = generated(dir);
  o.case_path = o.reference;  // an output naming an input
  EXPECT_THROW(dic_stage(o), data::InputError);
  o = generated(dir);
  o.frame_rate_Hz = -5.0;
  EXPECT_THROW(dic_stage(o), data::InputError);
  EXPECT_FALSE(fs::exists(dir / "c.h5"));
}

}  // namespace
}  // namespace kolsky::pipelines
