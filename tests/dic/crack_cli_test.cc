// `kolsky dic` on a crack that opens over three frames (issue 22, point 3): /dic/status marks
// points at the crack `discontinuity`, /dic/cracks holds one crack with its path on the truth's
// line, its opening per vertex and its initiation frame, cracks.csv and crack_tracks.csv are
// written beside the frame CSVs, and the PNG is drawn.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "crack_cases.h"
#include "kolsky/data/case_file.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kPathTolerancePx = 1.5;
constexpr double kJumpAbsolutePx = 0.05;
constexpr double kJumpRelative = 0.10;

TEST(CrackCli, CracksInTheCaseFileCsvAndPicture) {
  const fs::path dir =
      fs::temp_directory_path() / ("kolsky_dic_crack_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Frame 1 intact, frames 2 and 3 with a horizontal crack opening 0.3 and 0.7 px.
  testing::CrackCase c;
  c.angle_rad = 0.0;
  c.x0_px = 128.0;
  c.y0_px = 129.4;
  const double openings[3] = {0.0, 0.3, 0.7};
  for (int f = 0; f < 3; ++f) {
    c.opening_px = openings[f];
    const testing::CrackImages images = testing::render_crack_case(c);
    if (f == 0) cv::imwrite((dir / "ref.tif").string(), images.reference);
    cv::imwrite((dir / cv::format("frame_%04d.tif", f + 1)).string(), images.deformed);
  }
  const std::string d = dir.string();
  const std::string cmd =
      std::string(KOLSKY_BINARY) + " dic --reference " + d + "/ref.tif --frames '" + d +
      "/frame_%04d.tif' --subset-radius 15 --spacing 6 --frame-rate-Hz 5e5 "
      "--out " +
      d + "/case.h5 --csv " + d + "/csv --png-frames 3 > " + d + "/out.txt 2> " + d + "/err.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream out_file(dir / "out.txt");
  std::stringstream out;
  out << out_file.rdbuf();
  EXPECT_THAT(out.str(), HasSubstr("1 crack(s); crack 1: seen from frame 2, initiated at frame 2"));

  const data::CaseReader reader(dir / "case.h5");
  const auto codes = reader.read_int_matrix("/dic/status");
  const auto xs = reader.read_vector("/dic/x_px");
  const auto ys = reader.read_vector("/dic/y_px");
  ASSERT_EQ(codes.rows(), 3);
  // Points marked at the crack lie within a subset radius (+ 3 px) of it; the others within a
  // subset radius of it are split and valid (no grid row lies within 1.5 px of y0 = 129.4).
  int near = 0, near_valid = 0;
  for (Eigen::Index k = 0; k < codes.cols(); ++k) {
    EXPECT_NE(codes(0, k), static_cast<int>(PointStatus::discontinuity));  // intact frame
    const double distance = std::abs(ys[k] - c.y0_px);
    if (codes(2, k) == static_cast<int>(PointStatus::discontinuity)) {
      EXPECT_LT(distance, 15.0 + 3.0) << "x " << xs[k] << " y " << ys[k];
    }
    if (distance < 15.0 && xs[k] >= 20.0 && xs[k] <= 235.0) {
      ++near;
      near_valid += codes(2, k) == static_cast<int>(PointStatus::valid);
    }
  }
  EXPECT_GT(near, 100);
  EXPECT_GE(near_valid, 0.8 * near);
  EXPECT_EQ(reader.read_int_vector("/dic/cracks/crack_id"), std::vector<std::int64_t>{1});
  EXPECT_EQ(reader.read_vector("/dic/cracks/crack_initiation_frame"), std::vector<double>{2.0});
  EXPECT_NEAR(reader.read_vector("/dic/cracks/crack_initiation_time_s")[0], 4e-6, 1e-12);
  const auto frame = reader.read_int_vector("/dic/cracks/vertex_frame");
  const auto vy = reader.read_vector("/dic/cracks/vertex_y_px");
  const auto ty = reader.read_vector("/dic/cracks/vertex_tangent_x");
  const auto opening = reader.read_vector("/dic/cracks/opening_px");
  const auto measured = reader.read_int_vector("/dic/cracks/vertex_measured");
  int checked = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    EXPECT_NEAR(vy[i], c.y0_px, kPathTolerancePx);
    if (frame[i] != 3 || !measured[i]) continue;
    // The moving side is the line's left normal (0, 1) (image y down); a path running along
    // +x has the left normal (0, 1) too, so the opening is positive.
    const double expected = ty[i] > 0.0 ? openings[2] : -openings[2];
    EXPECT_NEAR(opening[i], expected, kJumpAbsolutePx + kJumpRelative * openings[2]);
    ++checked;
  }
  EXPECT_GT(checked, 10);
  std::ifstream tracks(dir / "csv" / "crack_tracks.csv");
  std::string header;
  std::getline(tracks, header);
  EXPECT_EQ(header,
            "crack,first_frame,initiation_frame,initiation_time_us,threshold_px,last_frame,"
            "last_length_px,last_max_jump_px");
  EXPECT_TRUE(fs::exists(dir / "csv" / "cracks.csv"));
  EXPECT_TRUE(fs::exists(dir / "case.dic_0003.png"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kolsky::dic
