// `kolsky dic` end to end on generated frames: the CSV contract (columns, invalid points with
// empty fields), the case file and sidecar, PNG pictures, frames and times from a camera file,
// and bad input named with a non-zero exit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "container_bytes.h"
#include "dic_test_util.h"
#include "kolsky/data/case_file.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("kolsky_dic_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const SpecklePattern pattern(testing::test_speckle(128));
    RenderOptions r;
    r.width_px = r.height_px = 128;
    r.supersampling = 2;
    r.noise_std = 0.01;
    r.bit_depth = 12;
    cv::imwrite((dir_ / "ref.tif").string(), render_speckle(pattern, r));
    for (int f = 1; f <= 2; ++f) {
      r.noise_seed = 10 + f;
      cv::imwrite((dir_ / cv::format("frame_%04d.tif", f)).string(),
                  render_speckle(pattern, r, fields::translation(0.5 * f, -0.25 * f)));
    }
    // ROI: the frame minus a flat hole in the middle.
    cv::Mat mask(128, 128, CV_8U, cv::Scalar(255));
    cv::circle(mask, cv::Point(64, 64), 12, cv::Scalar(0), cv::FILLED);
    cv::imwrite((dir_ / "mask.png").string(), mask);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int run(const std::string& args) {
    const std::string cmd = std::string(KOLSKY_BINARY) + " dic " + args + " > " +
                            (dir_ / "out.txt").string() + " 2> " + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path dir_;
};

TEST_F(Cli, WritesCaseFileCsvAndPictures) {
  const std::string d = dir_.string();
  ASSERT_EQ(run("--reference " + d + "/ref.tif --frames '" + d + "/frame_%04d.tif' --roi " + d +
                "/mask.png --subset-radius 10 --spacing 6 --interp bicubic --strain-radius 2 "
                "--out " +
                d + "/case.h5 --csv " + d + "/csv --png-frames 2"),
            0)
      << slurp(dir_ / "err.txt");
  const std::string out = slurp(dir_ / "out.txt");
  EXPECT_THAT(out, HasSubstr("subset radius 10 px"));
  EXPECT_THAT(out, HasSubstr("ZNCC cutoff"));
  std::ifstream csv(dir_ / "csv" / "frame_0002.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "x_px,y_px,u_px,v_px,exx,eyy,exy,cc,valid");
  int valid = 0, invalid = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) f.push_back(cell);
    if (line.back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 9u) << line;
    if (f[8] == "1") {
      ++valid;
      EXPECT_NEAR(std::stod(f[2]), 1.0, 0.05);
      EXPECT_NEAR(std::stod(f[3]), -0.5, 0.05);
    } else {
      ASSERT_EQ(f[8], "0");
      ++invalid;
      for (int c = 2; c < 8; ++c) EXPECT_EQ(f[c], "") << line;  // never a fake number
    }
  }
  EXPECT_GT(valid, 300);
  EXPECT_TRUE(fs::exists(dir_ / "case.dic.xdmf"));
  EXPECT_TRUE(fs::exists(dir_ / "case.dic_0002.png"));
  const data::CaseReader reader(dir_ / "case.h5");
  const auto u = reader.read_matrix("/dic/u_px");
  EXPECT_EQ(u.rows(), 2);
  EXPECT_EQ(u.cols(), static_cast<Eigen::Index>(reader.read_vector("/dic/x_px").size()));
  EXPECT_EQ(reader.unit("/dic/u_px"), "px");
  EXPECT_EQ(reader.unit("/dic/exx"), "1");
  EXPECT_EQ(reader.read_int_matrix("/dic/valid").rows(), 2);
}

// Without --subset-radius the radius follows Ncorr's rule for the frame size
// (ncorr_defaults: round((w + h) / 70) clamped to [10, 200], so 10 px for 128 x 128, not the
// 24 px of a 924 x 768 frame), and the printed settings say it is a default.
TEST_F(Cli, SubsetRadiusDefaultsToNcorrsRuleForTheFrameSize) {
  const std::string d = dir_.string();
  ASSERT_EQ(run("--reference " + d + "/ref.tif --frames " + d + "/frame_0001.tif --roi " + d +
                "/mask.png --spacing 8 --interp bicubic --out " + d + "/case.h5"),
            0)
      << slurp(dir_ / "err.txt");
  const std::string out = slurp(dir_ / "out.txt");
  EXPECT_THAT(out, HasSubstr("subset radius 10 px (Ncorr default)"));
  EXPECT_THAT(out, HasSubstr("spacing 8 px,"));
}

TEST_F(Cli, BadInputNamedWithNonZeroExit) {
  const std::string d = dir_.string();
  EXPECT_NE(
      run("--reference " + d + "/ref.tif --frames " + d + "/frame_0009.tif --out " + d + "/c.h5"),
      0);
  EXPECT_THAT(slurp(dir_ / "err.txt"), HasSubstr("frame_0009.tif"));
  cv::imwrite((dir_ / "small.tif").string(), cv::Mat(64, 64, CV_8U, cv::Scalar(3)));
  EXPECT_NE(run("--reference " + d + "/ref.tif --frames " + d + "/small.tif --out " + d + "/c.h5"),
            0);
  EXPECT_THAT(slurp(dir_ / "err.txt"), HasSubstr("small.tif"));
  EXPECT_FALSE(fs::exists(dir_ / "c.h5"));
  EXPECT_NE(run("--reference " + d + "/ref.tif --frames " + d +
                "/frame_0001.tif --spacing 0 "
                "--out " +
                d + "/c.h5"),
            0);
  EXPECT_THAT(slurp(dir_ / "err.txt"), HasSubstr("spacing"));
}

TEST_F(Cli, FramesAndTimesFromACameraFile) {
  // The reference and the two frames in one Kirana SVF (published layout, 2 MHz in its setup
  // XML): `--reference shot.svf` is its frame 0, `--frames shot.svf` all three.
  std::vector<cv::Mat> frames = {cv::imread((dir_ / "ref.tif").string(), cv::IMREAD_ANYDEPTH)};
  for (int f = 1; f <= 2; ++f)
    frames.push_back(
        cv::imread((dir_ / cv::format("frame_%04d.tif", f)).string(), cv::IMREAD_ANYDEPTH));
  testing::svf::published_svf("<?xml version=\"1.0\"?><Setup><FrameRate>2 MHz</FrameRate></Setup>",
                              frames)
      .b.write(dir_ / "shot.svf");
  const std::string d = dir_.string();
  ASSERT_EQ(run("--reference " + d + "/shot.svf --frames " + d +
                "/shot.svf --subset-radius 10 --spacing 8 --interp bicubic --out " + d + "/svf.h5"),
            0)
      << slurp(dir_ / "err.txt");
  EXPECT_THAT(slurp(dir_ / "out.txt"), HasSubstr("frame times from the camera file"));
  const data::CaseReader reader(dir_ / "svf.h5");
  const auto t = reader.read_vector("/dic/frame_time_s");
  ASSERT_EQ(t.size(), 3u);
  constexpr double kTimeTolerance_s = 1e-15;  // computed from the rate, not measured
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t[k], k * 0.5e-6, kTimeTolerance_s);
  // The same pixels as the TIFF files: the same fields, bit for bit.
  ASSERT_EQ(run("--reference " + d + "/ref.tif --frames " + d + "/ref.tif '" + d +
                "/frame_%04d.tif' --subset-radius 10 --spacing 8 --interp bicubic --out " + d +
                "/tif.h5"),
            0)
      << slurp(dir_ / "err.txt");
  const data::CaseReader tif(dir_ / "tif.h5");
  for (const char* field : {"/dic/u_px", "/dic/v_px", "/dic/valid"}) {
    const auto a = reader.read_matrix(field), b = tif.read_matrix(field);
    ASSERT_EQ(a.rows(), 3);
    ASSERT_EQ(a.cols(), b.cols());
    EXPECT_TRUE(((a.array() == b.array()) || (a.array().isNaN() && b.array().isNaN())).all())
        << field;
  }
  EXPECT_GT(reader.read_matrix("/dic/valid").row(2).sum(), 50);
}

}  // namespace
}  // namespace kolsky::dic
