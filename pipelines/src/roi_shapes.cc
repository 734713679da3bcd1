#include "kolsky/pipelines/roi_shapes.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::pipelines {

std::vector<RoiShape> parse_roi_shapes(const std::string& text, const std::string& origin) {
  std::vector<RoiShape> shapes;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& c : line) {
      if (c == ',' || c == '\r' || c == '\t') c = ' ';
    }
    std::istringstream words(line);
    std::string mode, kind;
    if (!(words >> mode)) continue;
    const std::string where = origin + ":" + std::to_string(line_no) + ": ";
    if (mode != "include" && mode != "exclude") {
      throw data::InputError(where + "expected include or exclude, got '" + mode + "'");
    }
    RoiShape s;
    s.include = mode == "include";
    words >> kind;
    std::size_t expected = 0;  // 0: polygon, any even count >= 6
    if (kind == "polygon") {
      s.kind = RoiShape::Kind::polygon;
    } else if (kind == "rect") {
      s.kind = RoiShape::Kind::rect;
      expected = 4;
    } else if (kind == "circle") {
      s.kind = RoiShape::Kind::circle;
      expected = 3;
    } else {
      throw data::InputError(where + "expected polygon, rect or circle, got '" + kind + "'");
    }
    std::string word;
    while (words >> word) {
      try {
        std::size_t used = 0;
        const double v = std::stod(word, &used);
        if (used != word.size() || !std::isfinite(v)) throw std::invalid_argument(word);
        s.values.push_back(v);
      } catch (const std::exception&) {
        throw data::InputError(where + "'" + word + "' is not a number");
      }
    }
    if (expected != 0 && s.values.size() != expected) {
      throw data::InputError(where + kind + " takes " + std::to_string(expected) +
                             " numbers, got " + std::to_string(s.values.size()));
    }
    if (expected == 0 && (s.values.size() < 6 || s.values.size() % 2 != 0)) {
      throw data::InputError(where + "a polygon takes x y pairs of at least three vertices");
    }
    if (s.kind == RoiShape::Kind::circle && !(s.values[2] > 0.0)) {
      throw data::InputError(where + "a circle's radius must be positive");
    }
    shapes.push_back(std::move(s));
  }
  return shapes;
}

cv::Mat apply_roi_shapes(const cv::Mat& base, const std::vector<RoiShape>& shapes) {
  cv::Mat mask;
  cv::compare(base, 0, mask, cv::CMP_NE);  // 255 inside, 0 outside, CV_8U
  for (const RoiShape& s : shapes) {
    const cv::Scalar colour(s.include ? 255 : 0);
    const auto& v = s.values;
    if (s.kind == RoiShape::Kind::circle) {
      cv::circle(
          mask, cv::Point(static_cast<int>(std::lround(v[0])), static_cast<int>(std::lround(v[1]))),
          static_cast<int>(std::lround(v[2])), colour, cv::FILLED, cv::LINE_8);
      continue;
    }
    std::vector<cv::Point> points;
    if (s.kind == RoiShape::Kind::rect) {
      const int x0 = static_cast<int>(std::lround(std::min(v[0], v[2])));
      const int x1 = static_cast<int>(std::lround(std::max(v[0], v[2])));
      const int y0 = static_cast<int>(std::lround(std::min(v[1], v[3])));
      const int y1 = static_cast<int>(std::lround(std::max(v[1], v[3])));
      points = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    } else {
      for (std::size_t i = 0; i + 1 < v.size(); i += 2) {
        points.emplace_back(static_cast<int>(std::lround(v[i])),
                            static_cast<int>(std::lround(v[i + 1])));
      }
    }
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{points}, colour, cv::LINE_8);
  }
  return mask;
}

}  // namespace kolsky::pipelines
