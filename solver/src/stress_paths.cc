#include "kolsky/solver/stress_paths.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <variant>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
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

std::vector<data::Point2> stress_path_points(const data::StressPathSpec& spec,
                                             const data::Specimen& specimen) {
  if (spec.from_flaw.empty()) return points_along(spec.polyline_m, spec.count);
  for (const auto& f : specimen.flaws) {
    const auto* slot = std::get_if<data::SlotFlaw>(&f);
    if (slot == nullptr || slot->name != spec.from_flaw) continue;
    const double c = std::cos(slot->angle_rad), s = std::sin(slot->angle_rad);
    const double hx = 0.5 * slot->length_m * c, hy = 0.5 * slot->length_m * s;
    const double ox = -s * spec.offset_m, oy = c * spec.offset_m;
    return points_along({{slot->centre_m.x - hx + ox, slot->centre_m.y - hy + oy},
                         {slot->centre_m.x + hx + ox, slot->centre_m.y + hy + oy}},
                        spec.count);
  }
  throw data::InputError("", 0, "stress_path.from_flaw",
                         "stress path '" + spec.name + "': no slot named '" + spec.from_flaw + "'");
}

std::vector<StressPathSeries> sample_stress_paths(const std::vector<StressPath>& paths,
                                                  const std::vector<Frame>& frames) {
  std::vector<StressPathSeries> out;
  for (const StressPath& path : paths) {
    StressPathSeries s;
    s.name = path.name;
    s.points = path.points;
    s.block = path.block;
    for (const Frame& f : frames) {
      s.frame_time_s.push_back(f.requested_time_s);
      const PathSample sample = sample_path(path, f.sxx.data(), f.syy.data(), f.sxy.data());
      s.max_principal_Pa.insert(s.max_principal_Pa.end(), sample.max_principal_Pa.begin(),
                                sample.max_principal_Pa.end());
      s.max_shear_Pa.insert(s.max_shear_Pa.end(), sample.max_shear_Pa.begin(),
                            sample.max_shear_Pa.end());
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<StressPathSeries> scenario_stress_paths(const std::vector<data::StressPathSpec>& specs,
                                                    const data::Specimen& specimen,
                                                    const Model& model,
                                                    const std::vector<Frame>& frames) {
  std::vector<StressPath> paths;
  for (const auto& spec : specs) {
    paths.push_back(locate_path(model, spec.name, stress_path_points(spec, specimen)));
  }
  return sample_stress_paths(paths, frames);
}

StressPathPeak stress_path_peak(const StressPathSeries& series, double before_s) {
  StressPathPeak p;
  p.max_principal_Pa = p.max_shear_Pa = std::numeric_limits<double>::quiet_NaN();
  p.principal_time_s = p.shear_time_s = std::numeric_limits<double>::quiet_NaN();
  for (int f = 0; f < series.num_frames(); ++f) {
    const double t = series.frame_time_s[f];
    if (!(t < before_s)) continue;
    const bool first = p.frames == 0;
    ++p.frames;
    for (int k = 0; k < series.num_points(); ++k) {
      const double principal = series.max_principal(f, k), shear = series.max_shear(f, k);
      if ((first && k == 0) || principal > p.max_principal_Pa) {
        p.max_principal_Pa = principal;
        p.principal_point = k + 1;
        p.principal_time_s = t;
      }
      if ((first && k == 0) || shear > p.max_shear_Pa) {
        p.max_shear_Pa = shear;
        p.shear_point = k + 1;
        p.shear_time_s = t;
      }
    }
  }
  return p;
}

double distance_to_path(const StressPathSeries& series, data::Point2 q) {
  const auto& pts = series.points;
  if (pts.empty()) return std::numeric_limits<double>::infinity();
  double best = std::hypot(q.x - pts[0].x, q.y - pts[0].y);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double ex = pts[i].x - pts[i - 1].x, ey = pts[i].y - pts[i - 1].y;
    const double len2 = ex * ex + ey * ey;
    const double w =
        len2 > 0.0
            ? std::clamp(((q.x - pts[i - 1].x) * ex + (q.y - pts[i - 1].y) * ey) / len2, 0.0, 1.0)
            : 0.0;
    best = std::min(best, std::hypot(q.x - pts[i - 1].x - w * ex, q.y - pts[i - 1].y - w * ey));
  }
  return best;
}

double first_crack_near_path(const StressPathSeries& series, const std::vector<CrackEvent>& cracks,
                             double distance_m) {
  double first = std::numeric_limits<double>::infinity();
  for (const CrackEvent& c : cracks) {
    if (c.time_s < first && distance_to_path(series, {c.x_m, c.y_m}) <= distance_m) {
      first = c.time_s;
    }
  }
  return first;
}

double stress_path_flaw_reach_m(const data::StressPathSpec& spec, const data::Specimen& specimen) {
  if (spec.from_flaw.empty()) return 0.0;
  for (const auto& f : specimen.flaws) {
    const auto* slot = std::get_if<data::SlotFlaw>(&f);
    if (slot != nullptr && slot->name == spec.from_flaw) {
      return std::abs(spec.offset_m) + 0.5 * slot->width_m;
    }
  }
  throw data::InputError("", 0, "stress_path.from_flaw",
                         "stress path '" + spec.name + "': no slot named '" + spec.from_flaw + "'");
}

void write_stress_paths_case(const std::filesystem::path& case_path,
                             const std::vector<StressPathSeries>& series) {
  if (series.empty()) return;
  data::CaseTransaction transaction(case_path);
  write_stress_paths_case(transaction, series);
  transaction.commit();
}

void write_stress_paths_case(data::CaseTransaction& transaction,
                             const std::vector<StressPathSeries>& series) {
  if (series.empty()) return;
  transaction.replace("/simulation/stress_paths", [&](data::GroupWriter& g) {
    g.set_attribute("count", static_cast<std::int64_t>(series.size()));
    g.set_attribute("sign", std::string("tension positive; in-plane sigma_1 and tau_max"));
    for (const auto& s : series) {
      data::GroupWriter p = g.subgroup(s.name);
      const Eigen::Index n = s.num_points(), f = s.num_frames();
      data::RowMatrixXd points(n, 2), principal(f, n), shear(f, n);
      for (Eigen::Index k = 0; k < n; ++k) {
        points(k, 0) = s.points[k].x;
        points(k, 1) = s.points[k].y;
      }
      for (Eigen::Index i = 0; i < f; ++i) {
        for (Eigen::Index k = 0; k < n; ++k) {
          principal(i, k) = s.max_principal(static_cast<int>(i), static_cast<int>(k));
          shear(i, k) = s.max_shear(static_cast<int>(i), static_cast<int>(k));
        }
      }
      p.write("points_m", points, "m");
      p.write("frame_time_s", s.frame_time_s, "s");
      p.write("max_principal_stress_Pa", principal, "Pa");
      p.write("max_shear_stress_Pa", shear, "Pa");
    }
  });
}

std::vector<std::filesystem::path> write_stress_paths_csv(
    const std::filesystem::path& dir, const std::vector<StressPathSeries>& series) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  for (const auto& s : series) {
    const std::filesystem::path path = dir / (s.name + ".csv");
    std::ostringstream out;
    out << "time_s,point,x_mm,y_mm,max_principal_MPa,max_shear_MPa\n" << std::setprecision(10);
    for (int f = 0; f < s.num_frames(); ++f) {
      for (int k = 0; k < s.num_points(); ++k) {
        out << s.frame_time_s[f] << ',' << k + 1 << ',' << s.points[k].x * 1e3 << ','
            << s.points[k].y * 1e3 << ',' << s.max_principal(f, k) * 1e-6 << ','
            << s.max_shear(f, k) * 1e-6 << '\n';
      }
    }
    data::write_file_atomically(path, out.str());
    written.push_back(path);
  }
  return written;
}

}  // namespace kolsky::solver
