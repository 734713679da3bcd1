#include "kolsky/pipelines/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

namespace kolsky::pipelines {
namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(SvgPlot, Base64MatchesRfc4648Vectors) {
  auto b = [](const std::string& s) {
    return base64(std::vector<unsigned char>(s.begin(), s.end()));
  };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

TEST(SvgPlot, NiceTicksCoverTheRange) {
  const auto t = nice_ticks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_NEAR(t.back(), 1.0, 1e-12);
  const auto u = nice_ticks(-3.7e-4, 9.1e-4, 6);
  // Ticks lie inside the range, each end within one step of it.
  ASSERT_GE(u.size(), 3u);
  const double step = u[1] - u[0];
  EXPECT_GE(u.front(), -3.7e-4);
  EXPECT_LT(u.front() - step, -3.7e-4);
  EXPECT_LE(u.back(), 9.1e-4);
  EXPECT_GT(u.back() + step, 9.1e-4);
}

TEST(SvgPlot, NonFiniteValuesBreakTheLine) {
  LinePlot p;
  p.title = "a <title>";
  p.series.push_back({"s", {0, 1, 2, 3, 4}, {0, 1, NAN, 3, 4}, "", false});
  const std::string svg = render_svg(p);
  EXPECT_EQ(count(svg, "<polyline"), 2);
  EXPECT_NE(svg.find("a &lt;title&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(SvgPlot, FieldPngHasTheGridSizeAndTransparentGaps) {
  FieldImage f;
  f.rows = 3;
  f.cols = 4;
  f.values = {0, 1, 2, 3, 4, 5, NAN, 7, 8, 9, 10, 11};
  const auto png = render_field_png(f, 2);
  const cv::Mat img = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.rows, 6);
  ASSERT_EQ(img.cols, 8);
  ASSERT_EQ(img.channels(), 4);
  EXPECT_EQ(img.at<cv::Vec4b>(2, 4)[3], 0);  // the NaN cell
  EXPECT_EQ(img.at<cv::Vec4b>(0, 0)[3], 255);
}

}  // namespace
}  // namespace kolsky::pipelines
