#pragma once
// Region-of-interest shapes for `kolsky roi` (docs/dic.md "Drawing the ROI"): include and
// exclude polygons, rectangles and circles in image pixels (x right, y down, pixel centres at
// integer coordinates), applied in order over a base mask.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct RoiShape {
  enum class Kind { polygon, rect, circle };
  bool include = true;
  Kind kind = Kind::polygon;
  // polygon: x0 y0 x1 y1 ... (at least three vertices); rect: x0 y0 x1 y1 (corners, inclusive);
  // circle: cx cy r.
  std::vector<double> values;
};

// One shape per line, `include|exclude polygon|rect|circle NUMBERS...` (what the page posts,
// and what `--shape` takes with commas or spaces). Blank lines are skipped. Throws
// data::InputError naming `origin` and the line for anything else.
std::vector<RoiShape> parse_roi_shapes(const std::string& text, const std::string& origin);

// `base` (CV_8U, 0 outside, non-zero inside) with the shapes painted in order: include sets
// 255, exclude sets 0. A pixel is painted when its centre lies inside the shape (OpenCV's
// fillPoly and circle rasterisation, 8-connected, no anti-aliasing).
cv::Mat apply_roi_shapes(const cv::Mat& base, const std::vector<RoiShape>& shapes);

}  // namespace kolsky::pipelines
