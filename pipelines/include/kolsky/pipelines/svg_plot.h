#pragma once
// Self-contained figures for reports: line plots as SVG text, scalar fields as PNG images
// (base64 for inline use). No network resources, no fonts beyond the browser's sans-serif.
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct PlotSeries {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;  // non-finite values break the line
  std::string color;      // CSS colour; empty picks from the palette
  bool dashed = false;
  bool markers = false;                   // a dot at every point
  std::vector<std::string> point_labels;  // text beside each point (empty: none)
};

struct LinePlot {
  std::string title;
  std::string x_label;  // with its unit, e.g. "time (us)"
  std::string y_label;
  std::vector<PlotSeries> series;
  int width_px = 640;
  int height_px = 400;
  // Logarithmic axes (base 10): values <= 0 are left out; ticks at 1, 2, 5 x 10^k.
  bool log_x = false;
  bool log_y = false;
};

std::string render_svg(const LinePlot& plot);

// "Nice" tick positions covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);
// Ticks of a log axis covering [lo, hi] (both > 0): 1, 2, 5 x 10^k when the range spans at
// most three decades, else the decades alone; nice linear steps when that gives fewer than 3.
std::vector<double> log_ticks(double lo, double hi);

// A scalar field on a grid (row-major, rows x cols; non-finite = no data, drawn transparent)
// as a colour-mapped PNG with `scale` pixels per cell. Symmetric limits around zero when
// `diverging`. Returns the PNG bytes.
struct FieldImage {
  std::vector<double> values;
  int rows = 0;
  int cols = 0;
  bool diverging = false;
  double lo = 0.0;  // colour limits; lo == hi picks the data range
  double hi = 0.0;
};
std::vector<unsigned char> render_field_png(const FieldImage& field, int scale);
// Colour bar for a FieldImage, as SVG.
std::string render_colorbar_svg(const FieldImage& field, const std::string& label);
void field_limits(const FieldImage& field, double* lo, double* hi);

std::string base64(const std::vector<unsigned char>& bytes);
std::string html_escape(const std::string& text);

}  // namespace kolsky::pipelines
