#include "kolsky/solver/stress_paths.h"

#include <cmath>
#include <limits>
#include <utility>

#include "kolsky/data/error.h"

namespace kolsky::solver {

std::vector<data::Point2> points_along(const std::vector<data::Point2>& polyline, int count) {
  if (polyline.size() < 2) throw data::InputError("a stress path needs at least two vertices");
  if (count < 2) throw data::InputError("a stress path needs at least two points");
  std::vector<double> arc(polyline.size(), 0.0);
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    arc[i] = arc[i - 1] +
             std::hypot(polyline[i].x - polyline[i - 1].x, polyline[i].y - polyline[i - 1].y);
  }
  const double total = arc.back();
  if (!(total > 0.0)) throw data::InputError("a stress path has zero length");
  std::vector<data::Point2> out;
  std::size_t seg = 1;
  for (int k = 0; k < count; ++k) {
    const double s = total * k / (count - 1);
    while (seg + 1 < polyline.size() && arc[seg] < s) ++seg;
    const double len = arc[seg] - arc[seg - 1];
    const double w = len > 0.0 ? std::min(1.0, std::max(0.0, (s - arc[seg - 1]) / len)) : 0.0;
    out.push_back({polyline[seg - 1].x + w * (polyline[seg].x - polyline[seg - 1].x),
                   polyline[seg - 1].y + w * (polyline[seg].y - polyline[seg - 1].y)});
  }
  return out;
}

std::vector<data::Point2> slot_face_polyline(const data::SlotFlaw& slot, int side,
                                             double clearance_m) {
  const double c = std::cos(slot.angle_rad), s = std::sin(slot.angle_rad);
  const double off = (side > 0 ? 1.0 : -1.0) * (0.5 * slot.width_m + clearance_m);
  const double hx = 0.5 * slot.length_m * c, hy = 0.5 * slot.length_m * s;
  const double ox = -s * off, oy = c * off;
  return {{slot.centre_m.x - hx + ox, slot.centre_m.y - hy + oy},
          {slot.centre_m.x + hx + ox, slot.centre_m.y + hy + oy}};
}

namespace {

// Barycentric containment with a relative tolerance, so points on shared edges are found.
bool contains(const Model& m, int b, data::Point2 p) {
  const int n = 3 * b;
  const double x0 = m.x0[n], y0 = m.y0[n], x1 = m.x0[n + 1], y1 = m.y0[n + 1];
  const double x2 = m.x0[n + 2], y2 = m.y0[n + 2];
  const double det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
  const double l1 = ((p.x - x0) * (y2 - y0) - (x2 - x0) * (p.y - y0)) / det;
  const double l2 = ((x1 - x0) * (p.y - y0) - (p.x - x0) * (y1 - y0)) / det;
  constexpr double kTol = 1e-9;
  return l1 >= -kTol && l2 >= -kTol && l1 + l2 <= 1.0 + kTol;
}

}  // namespace

StressPath locate_path(const Model& model, std::string name,
                       const std::vector<data::Point2>& points) {
  StressPath path;
  path.name = std::move(name);
  path.points = points;
  for (const auto& p : points) {
    int found = -1, nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < model.num_blocks && found < 0; ++b) {
      if (contains(model, b, p)) {
        found = b;
        break;
      }
      const int n = 3 * b;
      const double cx = (model.x0[n] + model.x0[n + 1] + model.x0[n + 2]) / 3.0;
      const double cy = (model.y0[n] + model.y0[n + 1] + model.y0[n + 2]) / 3.0;
      const double d = std::hypot(cx - p.x, cy - p.y);
      if (d < best) {
        best = d;
        nearest = b;
      }
    }
    path.block.push_back(found >= 0 ? found : nearest);
  }
  return path;
}

PathSample sample_path(const StressPath& path, const double* sxx, const double* syy,
                       const double* sxy) {
  PathSample out;
  for (const int b : path.block) {
    const double mean = 0.5 * (sxx[b] + syy[b]);
    const double r = std::hypot(0.5 * (sxx[b] - syy[b]), sxy[b]);
    out.max_principal_Pa.push_back(mean + r);
    out.max_shear_Pa.push_back(r);
  }
  return out;
}

}  // namespace kolsky::solver
