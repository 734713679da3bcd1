#include "kolsky/pipelines/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace kolsky::pipelines {
namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                          "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string fmt(double v) {
  std::ostringstream out;
  out << std::setprecision(4) << v;
  return out.str();
}

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-9) return "0";
  std::ostringstream out;
  const double mag = std::max(std::abs(v), step);
  if (mag >= 1e5 || mag < 1e-3) {
    out << std::setprecision(3) << v;
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    out << std::fixed << std::setprecision(decimals) << v;
  }
  return out.str();
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void finish() {
    if (!std::isfinite(lo)) {
      lo = 0.0;
      hi = 1.0;
    } else if (hi - lo <= std::abs(hi) * 1e-12 + 1e-300) {
      const double pad = std::abs(hi) > 0 ? std::abs(hi) * 0.1 : 1.0;
      lo -= pad;
      hi += pad;
    }
  }
};

// Viridis-like sequential map and a blue-white-red diverging map, t in [0, 1].
cv::Vec3b colour(double t, bool diverging) {
  t = std::clamp(t, 0.0, 1.0);
  double r, g, b;
  if (diverging) {
    if (t < 0.5) {
      const double s = t / 0.5;
      r = 0.23 + 0.77 * s;
      g = 0.30 + 0.70 * s;
      b = 0.75 + 0.25 * s;
    } else {
      const double s = (t - 0.5) / 0.5;
      r = 1.0 - 0.30 * s;
      g = 1.0 - 0.85 * s;
      b = 1.0 - 0.85 * s;
    }
  } else {
    // Piecewise-linear through five viridis anchor colours.
    const double anchors[5][3] = {{0.267, 0.005, 0.329},
                                  {0.231, 0.322, 0.545},
                                  {0.128, 0.567, 0.551},
                                  {0.369, 0.789, 0.383},
                                  {0.993, 0.906, 0.144}};
    const double s = t * 4.0;
    const int k = std::min(3, static_cast<int>(s));
    const double w = s - k;
    r = anchors[k][0] * (1 - w) + anchors[k + 1][0] * w;
    g = anchors[k][1] * (1 - w) + anchors[k + 1][1] * w;
    b = anchors[k][2] * (1 - w) + anchors[k + 1][2] * w;
  }
  return {static_cast<unsigned char>(255 * b), static_cast<unsigned char>(255 * g),
          static_cast<unsigned char>(255 * r)};
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0.0) || !(hi >= lo)) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int k1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const bool fine = k1 - k0 <= 3;
  for (int k = k0; k <= k1; ++k) {
    const double decade = std::pow(10.0, k);
    for (double m : {1.0, 2.0, 5.0}) {
      if (!fine && m != 1.0) continue;
      const double v = m * decade;
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  }
  if (ticks.size() < 3) {  // a narrow range: linear steps, placed on the log axis
    ticks.clear();
    for (double v : nice_ticks(lo, hi, 4)) {
      if (v > 0.0) ticks.push_back(v);
    }
  }
  return ticks;
}

std::string render_svg(const LinePlot& plot) {
  const double left = 78, right = 16, top = 34, bottom = 52;
  const double w = plot.width_px, h = plot.height_px;
  const double pw = w - left - right, ph = h - top - bottom;
  // Axis coordinates: the value, or its log10 on a log axis (non-positive values dropped).
  auto ax = [](double v, bool log) {
    if (!log) return v;
    return v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
  };
  Range xr, yr;
  for (const auto& s : plot.series) {
    for (double v : s.x) xr.add(ax(v, plot.log_x));
    for (double v : s.y) yr.add(ax(v, plot.log_y));
  }
  xr.finish();
  yr.finish();
  if (plot.log_x) {  // whole decades at the ends would waste space; pad by 5 % instead
    const double pad = 0.05 * (xr.hi - xr.lo);
    xr.lo -= pad;
    xr.hi += pad;
  }
  if (plot.log_y) {
    const double pad = 0.05 * (yr.hi - yr.lo);
    yr.lo -= pad;
    yr.hi += pad;
  }
  struct Tick {
    double at;  // axis coordinate
    std::string label;
  };
  auto ticks = [](const Range& r, bool log, int target) {
    std::vector<Tick> out;
    if (log) {
      for (double v : log_ticks(std::pow(10.0, r.lo), std::pow(10.0, r.hi))) {
        std::ostringstream label;
        label << std::setprecision(3) << v;
        out.push_back({std::log10(v), label.str()});
      }
    } else {
      const auto t = nice_ticks(r.lo, r.hi, target);
      const double step = t.size() > 1 ? t[1] - t[0] : 1.0;
      for (double v : t) out.push_back({v, tick_label(v, step)});
    }
    return out;
  };
  const auto xt = ticks(xr, plot.log_x, 6);
  const auto yt = ticks(yr, plot.log_y, 5);
  auto X = [&](double v) { return left + (v - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto Y = [&](double v) { return top + ph - (v - yr.lo) / (yr.hi - yr.lo) * ph; };

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" viewBox=\"0 0 " << w << " " << h
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << w / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">"
      << html_escape(plot.title) << "</text>\n";
  for (const auto& t : xt) {
    svg << "<line x1=\"" << fmt(X(t.at)) << "\" y1=\"" << top << "\" x2=\"" << fmt(X(t.at))
        << "\" y2=\"" << top + ph << "\" stroke=\"#eee\"/>";
    svg << "<text x=\"" << fmt(X(t.at)) << "\" y=\"" << top + ph + 16
        << "\" text-anchor=\"middle\">" << t.label << "</text>\n";
  }
  for (const auto& t : yt) {
    svg << "<line x1=\"" << left << "\" y1=\"" << fmt(Y(t.at)) << "\" x2=\"" << left + pw
        << "\" y2=\"" << fmt(Y(t.at)) << "\" stroke=\"#eee\"/>";
    svg << "<text x=\"" << left - 6 << "\" y=\"" << fmt(Y(t.at) + 4) << "\" text-anchor=\"end\">"
        << t.label << "</text>\n";
  }
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#333\"/>\n";
  svg << "<text x=\"" << left + pw / 2 << "\" y=\"" << h - 12 << "\" text-anchor=\"middle\">"
      << html_escape(plot.x_label) << "</text>\n";
  svg << "<text transform=\"translate(16," << top + ph / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << html_escape(plot.y_label) << "</text>\n";
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const std::string c = s.color.empty() ? kPalette[k % 8] : s.color;
    std::string points;
    auto flush = [&] {
      if (!points.empty()) {
        svg << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.6\""
            << (s.dashed ? " stroke-dasharray=\"6 3\"" : "") << " points=\"" << points << "\"/>\n";
      }
      points.clear();
    };
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      const double x = ax(s.x[i], plot.log_x), y = ax(s.y[i], plot.log_y);
      if (!std::isfinite(x) || !std::isfinite(y)) {
        flush();
        continue;
      }
      points += fmt(X(x)) + "," + fmt(Y(y)) + " ";
      if (s.markers) {
        svg << "<circle cx=\"" << fmt(X(x)) << "\" cy=\"" << fmt(Y(y)) << "\" r=\"3.5\" fill=\""
            << c << "\"/>";
      }
      if (i < s.point_labels.size() && !s.point_labels[i].empty()) {
        svg << "<text x=\"" << fmt(X(x) + 6) << "\" y=\"" << fmt(Y(y) - 6)
            << "\" font-size=\"11\" fill=\"" << c << "\">" << html_escape(s.point_labels[i])
            << "</text>";
      }
    }
    flush();
    const double ly = top + 14 + 16 * static_cast<double>(k);
    svg << "<line x1=\"" << left + pw - 150 << "\" y1=\"" << ly - 4 << "\" x2=\"" << left + pw - 128
        << "\" y2=\"" << ly - 4 << "\" stroke=\"" << c << "\" stroke-width=\"2\""
        << (s.dashed ? " stroke-dasharray=\"6 3\"" : "") << "/>";
    svg << "<text x=\"" << left + pw - 122 << "\" y=\"" << ly << "\">" << html_escape(s.name)
        << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

void field_limits(const FieldImage& field, double* lo, double* hi) {
  if (field.lo < field.hi) {
    *lo = field.lo;
    *hi = field.hi;
    return;
  }
  Range r;
  for (double v : field.values) r.add(v);
  r.finish();
  *lo = r.lo;
  *hi = r.hi;
  if (field.diverging) {
    const double m = std::max(std::abs(*lo), std::abs(*hi));
    *lo = -m;
    *hi = m;
  }
}

std::vector<unsigned char> render_field_png(const FieldImage& field, int scale) {
  double lo = 0.0, hi = 1.0;
  field_limits(field, &lo, &hi);
  cv::Mat image(field.rows * scale, field.cols * scale, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  for (int r = 0; r < field.rows; ++r) {
    for (int c = 0; c < field.cols; ++c) {
      const double v = field.values[static_cast<std::size_t>(r) * field.cols + c];
      if (!std::isfinite(v)) continue;
      const cv::Vec3b col = colour((v - lo) / (hi - lo), field.diverging);
      image(cv::Rect(c * scale, r * scale, scale, scale)) = cv::Scalar(col[0], col[1], col[2], 255);
    }
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", image, png);
  return png;
}

std::string render_colorbar_svg(const FieldImage& field, const std::string& label) {
  double lo = 0.0, hi = 1.0;
  field_limits(field, &lo, &hi);
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"90\" height=\"260\" "
         "font-family=\"sans-serif\" font-size=\"11\">";
  const int steps = 40;
  for (int k = 0; k < steps; ++k) {
    const cv::Vec3b c = colour(1.0 - (k + 0.5) / steps, field.diverging);
    svg << "<rect x=\"8\" y=\"" << 10 + k * 5 << "\" width=\"16\" height=\"5\" fill=\"rgb("
        << int(c[2]) << "," << int(c[1]) << "," << int(c[0]) << ")\"/>";
  }
  for (double v : nice_ticks(lo, hi, 5)) {
    const double y = 10 + (hi - v) / (hi - lo) * 200;
    svg << "<text x=\"28\" y=\"" << fmt(y + 4) << "\">" << tick_label(v, (hi - lo) / 5)
        << "</text>";
  }
  svg << "<text x=\"4\" y=\"232\">" << html_escape(label) << "</text></svg>";
  return svg.str();
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | ((i + 1 < bytes.size() ? bytes[i + 1] : 0) << 8) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace kolsky::pipelines
