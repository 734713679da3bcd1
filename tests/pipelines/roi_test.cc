// `kolsky roi`: the shapes' rasterisation, their parser, the non-interactive --shape path, and
// the page driven in headless Chromium (a polygon drawn by clicks on the canvas, then Save)
// against the mask the same polygon gives through --shape.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <thread>

#include "kolsky/data/error.h"
#include "kolsky/pipelines/roi_shapes.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

using kolsky::testing::run_kolsky;
using kolsky::testing::ScratchDir;

TEST(RoiShapes, IncludeRectThenExcludeCircleAndPolygon) {
  const cv::Mat empty(60, 80, CV_8U, cv::Scalar(0));
  auto shapes = parse_roi_shapes("include rect 10 5 49 34\n\nexclude circle 30,20,3\n", "t");
  cv::Mat m = apply_roi_shapes(empty, shapes);
  // The rectangle's corners are inclusive: 40 x 30 px; the circle (inside it) removes as many
  // pixels as it paints alone.
  const cv::Mat circle = apply_roi_shapes(empty, parse_roi_shapes("include circle 30 20 3", "t"));
  EXPECT_EQ(cv::countNonZero(m), 40 * 30 - cv::countNonZero(circle));
  EXPECT_EQ(m.at<uchar>(5, 10), 255);
  EXPECT_EQ(m.at<uchar>(34, 49), 255);
  EXPECT_EQ(m.at<uchar>(35, 49), 0);
  EXPECT_EQ(m.at<uchar>(20, 30), 0);
  // A triangle hole cut afterwards; shapes apply in order.
  m = apply_roi_shapes(m, parse_roi_shapes("exclude polygon 10 5 20 5 10 15", "t"));
  EXPECT_EQ(m.at<uchar>(6, 11), 0);
  EXPECT_EQ(m.at<uchar>(30, 45), 255);
}

TEST(RoiShapes, BadLinesNameTheLine) {
  const auto message = [](const std::string& text) {
    try {
      parse_roi_shapes(text, "shapes.txt");
    } catch (const data::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("include rect 1 2 3\n").find("shapes.txt:1: rect takes 4 numbers"),
            std::string::npos);
  EXPECT_NE(message("\nkeep rect 1 2 3 4").find("shapes.txt:2: expected include or exclude"),
            std::string::npos);
  EXPECT_NE(message("include polygon 1 2 3 4").find("at least three vertices"), std::string::npos);
  EXPECT_NE(message("include circle 1 2 x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("exclude circle 1 2 0").find("radius must be positive"), std::string::npos);
}

void write_reference(const std::filesystem::path& path) {
  cv::Mat image(120, 160, CV_16U);
  cv::randu(image, 0, 1023);
  ASSERT_TRUE(cv::imwrite(path.string(), image));
}

TEST(RoiCommand, ShapesWriteTheMaskAtOnceAndBadInputExitsTwo) {
  ScratchDir dir("roi_cli");
  write_reference(dir / "ref.tif");
  const auto r = run_kolsky("roi " + (dir / "ref.tif").string() + " --out " +
                            (dir / "m.png").string() + " --shape 'include rect 20,10,59,49'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat m = cv::imread((dir / "m.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(m), 40 * 40);
  const auto bad = run_kolsky("roi " + (dir / "ref.tif").string() + " --out " +
                              (dir / "n.png").string() + " --shape 'include rect 1,2'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--shape:1: rect takes 4 numbers"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "n.png"));
  const auto empty = run_kolsky("roi " + (dir / "ref.tif").string() + " --out " +
                                (dir / "n.png").string() + " --shape 'exclude rect 1,2,3,4'");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.output.find("empty"), std::string::npos) << empty.output;
}

std::string chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(c)) return c;
  }
  return "";
}

TEST(RoiCommand, PageDrivenInHeadlessChromiumSavesTheDrawnPolygon) {
  const std::string browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  ScratchDir dir("roi_page");
  write_reference(dir / "ref.tif");
  const std::string log = (dir / "roi.log").string();
  // The server in the background; it stops by itself on save (or after 60 s).
  const std::string serve = std::string(KOLSKY_BINARY) + " roi " + (dir / "ref.tif").string() +
                            " --out " + (dir / "drawn.png").string() + " --timeout-s 60 > " + log +
                            " 2>&1; echo $? > " + (dir / "rc").string();
  std::thread server([&] { std::system(serve.c_str()); });
  std::string url;
  const std::regex url_re("http://127\\.0\\.0\\.1:([0-9]+)/");
  for (int i = 0; i < 200 && url.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::smatch match;
    const std::string text = kolsky::testing::read_text_file(log);
    if (std::regex_search(text, match, url_re)) url = match.str(0);
  }
  ASSERT_FALSE(url.empty()) << kolsky::testing::read_text_file(log);
  // Clicks at four vertices with the include-polygon tool, close, save.
  const std::string drive =
      "tool:include-polygon;click:30,20;click:120,25;click:110,90;click:40,100;close;save";
  const std::string cmd = "timeout 60 " + browser +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update"
                          " --disable-sync --user-data-dir=" +
                          (dir / "profile").string() + " --virtual-time-budget=10000 --dump-dom '" +
                          url + "?drive=" + drive + "' > " + (dir / "dom.html").string() +
                          " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  server.join();
  EXPECT_EQ(kolsky::testing::read_text_file(dir / "rc"), "0\n")
      << kolsky::testing::read_text_file(log);
  EXPECT_NE(kolsky::testing::read_text_file(dir / "dom.html").find("data-saved=\"1\""),
            std::string::npos);
  const auto expected =
      run_kolsky("roi " + (dir / "ref.tif").string() + " --out " + (dir / "expected.png").string() +
                 " --shape 'include polygon 30,20,120,25,110,90,40,100'");
  ASSERT_EQ(expected.exit_code, 0) << expected.output;
  const cv::Mat drawn = cv::imread((dir / "drawn.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat want = cv::imread((dir / "expected.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(drawn.empty());
  ASSERT_EQ(drawn.size(), want.size());
  EXPECT_GT(cv::countNonZero(want), 5000);
  EXPECT_EQ(cv::countNonZero(drawn != want), 0);
}

}  // namespace
}  // namespace kolsky::pipelines
