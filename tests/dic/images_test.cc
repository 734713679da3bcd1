// Frames: bit depths kept, colour converted with a warning, multi-page TIFF, sequences (list,
// glob, numbered pattern), frame times, and every bad input named. Camera containers have their
// own tests (svf_test.cc, ...).
#include "kolsky/dic/images.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "kolsky/data/error.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class Images : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("kolsky_dic_images_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static cv::Mat ramp(int depth, int max_value) {
    cv::Mat m(24, 32, depth);
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c) {
        const int v = (r * 131 + c * 977) % (max_value + 1);
        if (depth == CV_8U)
          m.at<unsigned char>(r, c) = static_cast<unsigned char>(v);
        else
          m.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(v);
      }
    return m;
  }
  static bool same(const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
  }
  fs::path dir_;
};

TEST_F(Images, GreyDepthsAreKeptExactly) {
  const cv::Mat m8 = ramp(CV_8U, 255), m12 = ramp(CV_16U, 4095), m16 = ramp(CV_16U, 65535);
  cv::imwrite((dir_ / "a8.tif").string(), m8);
  cv::imwrite((dir_ / "a12.png").string(), m12);
  cv::imwrite((dir_ / "a16.tif").string(), m16);
  std::vector<std::string> warnings;
  EXPECT_TRUE(same(read_frame({dir_ / "a8.tif"}, &warnings), m8));
  const cv::Mat r12 = read_frame({dir_ / "a12.png"}, &warnings);
  EXPECT_TRUE(same(r12, m12));  // 12-bit data stay in the 16-bit container, not scaled
  double hi = 0;
  cv::minMaxLoc(r12, nullptr, &hi);
  EXPECT_LE(hi, 4095);
  EXPECT_GT(hi, 255);
  EXPECT_TRUE(same(read_frame({dir_ / "a16.tif"}, &warnings), m16));
  EXPECT_TRUE(warnings.empty());
}

TEST_F(Images, JpegAndColourConvertedWithWarning) {
  cv::Mat colour(20, 20, CV_8UC3, cv::Scalar(10, 100, 200));
  cv::imwrite((dir_ / "c.png").string(), colour);
  cv::imwrite((dir_ / "c.jpg").string(), colour);
  std::vector<std::string> warnings;
  const cv::Mat g = read_frame({dir_ / "c.png"}, &warnings);
  EXPECT_EQ(g.channels(), 1);
  EXPECT_EQ(g.depth(), CV_8U);
  // ITU-R BT.601 luma of (B, G, R) = (10, 100, 200): 0.114 * 10 + 0.587 * 100 + 0.299 * 200.
  EXPECT_NEAR(g.at<unsigned char>(5, 5), 0.114 * 10 + 0.587 * 100 + 0.299 * 200, 1.0);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("c.png"));
  EXPECT_THAT(warnings[0], HasSubstr("grey"));
  EXPECT_EQ(read_frame({dir_ / "c.jpg"}, &warnings).channels(), 1);
}

TEST_F(Images, MultiPageTiffIsASequence) {
  const std::vector<cv::Mat> pages = {ramp(CV_16U, 1023), ramp(CV_16U, 1000), ramp(CV_16U, 900)};
  ASSERT_TRUE(cv::imwritemulti((dir_ / "m.tif").string(), pages));
  EXPECT_EQ(frame_count(dir_ / "m.tif"), 3);
  const auto seq = sequence_from_list({dir_ / "m.tif"});
  ASSERT_EQ(seq.size(), 3u);
  for (int p = 0; p < 3; ++p) EXPECT_TRUE(same(read_frame(seq[p], nullptr), pages[p])) << p;
  EXPECT_EQ(seq[2].name(), (dir_ / "m.tif").string() + "[2]");
}

TEST_F(Images, SequencesFromGlobAndPattern) {
  for (int i = 0; i < 4; ++i) {
    cv::imwrite((dir_ / cv::format("frame_%04d.png", i)).string(), ramp(CV_8U, 200 + i));
  }
  EXPECT_EQ(sequence_from_glob((dir_ / "frame_*.png").string()).size(), 4u);
  const auto p = expand_sequence({(dir_ / "frame_%04d.png").string()});
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[3].path.filename(), "frame_0003.png");
  EXPECT_EQ(sequence_from_pattern((dir_ / "frame_%04d.png").string(), 1, 2).size(), 2u);
  // A missing frame inside a counted pattern names the file.
  try {
    sequence_from_pattern((dir_ / "frame_%04d.png").string(), 2, 5);
    FAIL() << "no error for a missing frame";
  } catch (const data::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame_0004.png"));
  }
  EXPECT_THROW(sequence_from_glob((dir_ / "nothing_*.tif").string()), data::InputError);
}

TEST_F(Images, BadFilesAreNamed) {
  std::ofstream(dir_ / "empty.tif").close();
  std::ofstream(dir_ / "junk.png") << "this is not an image";
  for (const std::string name : {"empty.tif", "junk.png", "missing.tif"}) {
    try {
      read_frame({dir_ / name}, nullptr);
      FAIL() << "no error for " << name;
    } catch (const data::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(name));
    }
  }
  EXPECT_THROW(sequence_from_list({dir_ / "missing.tif"}), data::InputError);
}

// Issue 27: a JPEG cut short used to load with only libjpeg's warning and exit 0.
TEST_F(Images, TruncatedJpegIsAnError) {
  cv::Mat speckle(64, 80, CV_8U);
  cv::randu(speckle, 0, 255);
  const std::string whole = (dir_ / "whole.jpg").string();
  ASSERT_TRUE(cv::imwrite(whole, speckle));
  EXPECT_EQ(read_frame({whole}, nullptr).size(), speckle.size());  // the whole file reads
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::size_t keep : {bytes.size() - 2, bytes.size() / 2, std::size_t{700}}) {
    const fs::path cut = dir_ / ("cut" + std::to_string(keep) + ".jpg");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, keep);
    try {
      read_frame({cut}, nullptr);
      FAIL() << "accepted a JPEG cut at " << keep << " of " << bytes.size() << " bytes";
    } catch (const data::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("truncated"));
      EXPECT_THAT(e.what(), HasSubstr(cut.filename().string()));
    }
  }
}

TEST_F(Images, FrameTimes) {
  const auto t = frame_times_from_rate(3, 5e5, 1e-6);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[2], 1e-6 + 2.0 / 5e5);
  std::ofstream(dir_ / "times.txt") << "time_s\n# comment\n0.0\n2e-6\n\n4.5e-6\n";
  const auto r = read_frame_times(dir_ / "times.txt", 3);
  EXPECT_DOUBLE_EQ(r[2], 4.5e-6);
  EXPECT_THROW(read_frame_times(dir_ / "times.txt", 4), data::InputError);
  std::ofstream(dir_ / "bad.txt") << "0.0\nabc\n";
  try {
    read_frame_times(dir_ / "bad.txt", 2);
    FAIL();
  } catch (const data::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.txt:2"));
  }
}

}  // namespace
}  // namespace kolsky::dic
