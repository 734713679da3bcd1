// `kolsky frames`: the listing of a camera file, the export to 16-bit TIFF (a round trip: the
// TIFFs read back equal the container's frames, the times file reads as --frame-times), no
// temporaries left, inputs never overwritten, bad files named with exit status 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "../dic/container_bytes.h"
#include "kolsky/dic/camera_files.h"
#include "kolsky/dic/images.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;
using kolsky::testing::run_kolsky;
using kolsky::testing::ScratchDir;
using ::testing::HasSubstr;

const std::string kXml =
    "<?xml version=\"1.0\"?><Setup><FrameRate>5 MHz</FrameRate><Exposure>100 ns</Exposure>"
    "<TriggerDelay unit=\"us\">1.5</TriggerDelay></Setup>";

TEST(Frames, ListsAndExportsSixteenBitTiff) {
  ScratchDir dir("frames_export");
  const auto svf = dic::testing::svf::published_svf(kXml);
  svf.b.write(dir / "shot.svf");
  const auto r =
      run_kolsky("frames " + (dir / "shot.svf").string() + " --to " + (dir / "tiff").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("format: Kirana SVF"));
  EXPECT_THAT(r.output, HasSubstr("frames: 3 of 12 x 9 px"));
  EXPECT_THAT(r.output, HasSubstr("frame rate: 5000000 Hz"));
  EXPECT_THAT(r.output, HasSubstr("exposure: 1e-07 s"));
  EXPECT_THAT(r.output, HasSubstr("frame times (s, from the trigger): 1.5e-06 1.7e-06 1.9e-06"));
  for (int k = 0; k < 3; ++k) {
    const fs::path tif = dir / "tiff" / cv::format("shot_%04d.tif", k);
    const cv::Mat back = cv::imread(tif.string(), cv::IMREAD_ANYDEPTH);
    EXPECT_EQ(back.type(), CV_16U) << tif;
    EXPECT_TRUE(dic::testing::same_image(back, svf.frames[k])) << tif;
  }
  const auto times = dic::read_frame_times(dir / "tiff" / "shot_times.txt", 3);
  const auto info = dic::read_container_info(dir / "shot.svf");
  constexpr double kTimesFileTolerance_s = 1e-15;  // 9 significant digits of ~1e-6 s
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(times[k], info.frame_time_s[k], kTimesFileTolerance_s);
  for (const auto& e : fs::directory_iterator(dir / "tiff"))
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-")));
  // The exported TIFFs are frames like any other: listed from the first one.
  const auto t = run_kolsky("frames " + (dir / "tiff" / "shot_0001.tif").string());
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(t.output, HasSubstr("1 of 12 x 9 px, 16-bit container"));
}

TEST(Frames, PhotronTwelveBitRoundTripsThroughTiff) {
  ScratchDir dir("frames_mraw");
  std::vector<cv::Mat> frames;
  std::string packed;
  for (int k = 0; k < 2; ++k) {
    frames.push_back(dic::testing::test_frame16(10, 4, k, 4095));
    packed += dic::testing::packed_msb_first(frames.back(), 12);
  }
  kolsky::testing::write_text_file(dir / "rec.mraw", packed);
  kolsky::testing::write_text_file(dir / "rec.cih",
                                   "Record Rate(fps) : 50000\nStart Frame : 0\nImage Width : 10\n"
                                   "Image Height : 4\nTotal Frame : 2\nColor Type : Mono\n"
                                   "Color Bit : 12\nFile Format : MRaw\n");
  const auto r =
      run_kolsky("frames " + (dir / "rec.cih").string() + " --to " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Photron MRAW (.cih) (pixels in"));
  EXPECT_THAT(r.output, HasSubstr("12-bit packed"));
  EXPECT_THAT(r.output, HasSubstr("frame times (s, from the trigger): 0 2e-05"));
  for (int k = 0; k < 2; ++k) {
    const cv::Mat back =
        cv::imread((dir / "out" / cv::format("rec_%04d.tif", k)).string(), cv::IMREAD_ANYDEPTH);
    EXPECT_TRUE(dic::testing::same_image(back, frames[k])) << k;
  }
}

TEST(Frames, EightBitFramesExportWithTheirValues) {
  ScratchDir dir("frames_8bit");
  cv::Mat m(6, 5, CV_8U);
  for (int i = 0; i < m.rows * m.cols; ++i) m.data[i] = static_cast<unsigned char>(7 * i);
  cv::imwrite((dir / "eight.png").string(), m);
  const auto r =
      run_kolsky("frames " + (dir / "eight.png").string() + " --to " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat back = cv::imread((dir / "out" / "eight_0000.tif").string(), cv::IMREAD_ANYDEPTH);
  cv::Mat expected;
  m.convertTo(expected, CV_16U);  // the same numbers, in a 16-bit container
  EXPECT_TRUE(dic::testing::same_image(back, expected));
}

TEST(Frames, NeverOverwritesTheInput) {
  ScratchDir dir("frames_input");
  dic::testing::svf::published_svf(kXml).b.write(dir / "shot.svf");
  const auto size = fs::file_size(dir / "shot.svf");
  fs::create_directories(dir / "out");
  fs::create_symlink(dir / "shot.svf", dir / "out" / "shot_0001.tif");
  const auto r =
      run_kolsky("frames " + (dir / "shot.svf").string() + " --to " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("would overwrite the input"));
  EXPECT_THAT(r.output, HasSubstr("shot_0001.tif"));
  EXPECT_EQ(fs::file_size(dir / "shot.svf"), size);
  EXPECT_FALSE(fs::exists(dir / "out" / "shot_0000.tif"));  // checked before any write
}

TEST(Frames, BadFileNamedWithExitTwo) {
  ScratchDir dir("frames_bad");
  auto svf = dic::testing::svf::published_svf(kXml);
  svf.b.u16(dic::testing::svf::kInfoAt + 16, 2);  // compression type 2
  svf.b.write(dir / "packed.svf");
  const auto r = run_kolsky("frames " + (dir / "packed.svf").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("packed.svf"));
  EXPECT_THAT(r.output, HasSubstr("compression type 2"));
}

}  // namespace
}  // namespace kolsky::pipelines
