#include "kolsky/data/geometry.h"

#include <algorithm>
#include <cmath>

#include "kolsky/data/units.h"

namespace kolsky::data {
namespace {

// Segments of an arc of radius r needed for chord sagitta <= err.
int arc_segments(double r, double sweep_rad, double err) {
  if (r <= 0.0) return 1;
  const double ratio = std::clamp(1.0 - err / r, -1.0, 1.0);
  const double max_step = std::max(2.0 * std::acos(ratio), 1e-3);
  return std::max(4, static_cast<int>(std::ceil(sweep_rad / max_step)));
}

Point2 to_world(Point2 centre, double angle, double u, double v) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {centre.x + c * u - s * v, centre.y + s * u + c * v};
}

Point2 to_local(Point2 centre, double angle, Point2 p) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double dx = p.x - centre.x, dy = p.y - centre.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool inside_polygon(const std::vector<Point2>& poly, Point2 p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point2& a = poly[i];
    const Point2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

double cross(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool segments_cross(Point2 a, Point2 b, Point2 c, Point2 d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b);
  const double d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

}  // namespace

std::vector<Point2> flaw_polygon(const Flaw& flaw, double err) {
  std::vector<Point2> poly;
  if (const auto* slot = std::get_if<SlotFlaw>(&flaw)) {
    const double half_w = slot->width_m / 2.0;
    if (slot->ends == SlotEnds::square) {
      const double half_l = slot->length_m / 2.0;
      for (auto [u, v] :
           {std::pair{half_l, -half_w}, {half_l, half_w}, {-half_l, half_w}, {-half_l, -half_w}}) {
        poly.push_back(to_world(slot->centre_m, slot->angle_rad, u, v));
      }
      return poly;
    }
    // Rounded ends: semicircles of radius w/2 centred w/2 inside each tip.
    const double half_straight = std::max(0.0, slot->length_m / 2.0 - half_w);
    const int n = arc_segments(half_w, units::pi, err);
    for (int end = 0; end < 2; ++end) {
      const double cu = end == 0 ? half_straight : -half_straight;
      const double start = end == 0 ? -units::pi / 2.0 : units::pi / 2.0;
      for (int k = 0; k <= n; ++k) {
        const double a = start + units::pi * k / n;
        poly.push_back(to_world(slot->centre_m, slot->angle_rad, cu + half_w * std::cos(a),
                                half_w * std::sin(a)));
      }
    }
    return poly;
  }
  const auto& e = std::get<EllipseFlaw>(flaw);
  const int n =
      arc_segments(std::min(e.axis_1_m, e.axis_2_m) / 2.0, 2.0 * units::pi, err) *
      std::max(1, static_cast<int>(std::ceil(std::max(e.axis_1_m, e.axis_2_m) /
                                             std::max(1e-12, std::min(e.axis_1_m, e.axis_2_m)))));
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * units::pi * k / n;
    poly.push_back(to_world(e.centre_m, e.angle_rad, e.axis_1_m / 2.0 * std::cos(a),
                            e.axis_2_m / 2.0 * std::sin(a)));
  }
  return poly;
}

std::vector<Point2> outline_polygon(const Outline& outline, double err) {
  std::vector<Point2> poly;
  if (outline.shape == OutlineShape::rectangle) {
    const double hx = outline.length_m / 2.0, hy = outline.height_m / 2.0;
    return {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  }
  const double r = outline.diameter_m / 2.0;
  const int n = arc_segments(r, 2.0 * units::pi, err);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * units::pi * k / n;
    poly.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return poly;
}

bool inside_outline(const Outline& outline, Point2 p) {
  if (outline.shape == OutlineShape::rectangle) {
    return std::abs(p.x) <= outline.length_m / 2.0 && std::abs(p.y) <= outline.height_m / 2.0;
  }
  const double r = outline.diameter_m / 2.0;
  return p.x * p.x + p.y * p.y <= r * r;
}

bool inside_flaw(const Flaw& flaw, Point2 p) {
  if (const auto* slot = std::get_if<SlotFlaw>(&flaw)) {
    const Point2 q = to_local(slot->centre_m, slot->angle_rad, p);
    const double half_w = slot->width_m / 2.0;
    const double half_l = slot->length_m / 2.0;
    if (slot->ends == SlotEnds::square) return std::abs(q.x) <= half_l && std::abs(q.y) <= half_w;
    const double half_straight = std::max(0.0, half_l - half_w);
    const double dx = std::max(0.0, std::abs(q.x) - half_straight);
    return dx * dx + q.y * q.y <= half_w * half_w;
  }
  const auto& e = std::get<EllipseFlaw>(flaw);
  const Point2 q = to_local(e.centre_m, e.angle_rad, p);
  const double a = e.axis_1_m / 2.0, b = e.axis_2_m / 2.0;
  return (q.x * q.x) / (a * a) + (q.y * q.y) / (b * b) <= 1.0;
}

bool inside_material(const Specimen& specimen, Point2 p) {
  if (!inside_outline(specimen.outline, p)) return false;
  return std::none_of(specimen.flaws.begin(), specimen.flaws.end(),
                      [&](const Flaw& f) { return inside_flaw(f, p); });
}

bool polygons_intersect(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  if (a.empty() || b.empty()) return false;
  if (inside_polygon(b, a.front()) || inside_polygon(a, b.front())) return true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Point2 a0 = a[i], a1 = a[(i + 1) % a.size()];
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (segments_cross(a0, a1, b[j], b[(j + 1) % b.size()])) return true;
    }
  }
  return false;
}

}  // namespace kolsky::data
