#include "kolsky/dic/cracks.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace kolsky::dic {

bool CrackOptions::validate(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(link_distance_px >= 0.0)) return fail("crack link distance must be >= 0");
  if (!(link_angle_deg > 0.0 && link_angle_deg <= 90.0)) {
    return fail("crack link angle must lie in (0, 90] degrees");
  }
  if (min_sites < 1) return fail("a crack needs at least one site");
  if (!(vertex_spacing_px >= 0.0)) return fail("crack vertex spacing must be >= 0");
  if (!(side_reach_px >= 0.0)) return fail("crack side reach must be >= 0");
  if (!(initiation_sigma > 0.0)) return fail("crack initiation sigma must be > 0");
  if (!(min_initiation_jump_px >= 0.0)) return fail("minimum initiation jump must be >= 0");
  if (!(match_distance_px >= 0.0)) return fail("crack match distance must be >= 0");
  return true;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
// Points this close to the path are on no side (the line's position is known to about 1 px).
constexpr double kSideGapPx = 2.0;
// A side's field needs this many valid points to be fitted (constant plus gradient).
constexpr int kMinSidePoints = 4;

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

struct SideFit {
  bool ok = false;
  double u = 0, v = 0, sd_u = 0, sd_v = 0;  // at the vertex
};

// Least squares u = a + b_t s_t + b_n s_n over the points (the gradient terms dropped when the
// points do not span them); the intercept and its standard error.
SideFit fit_side(const std::vector<double>& st, const std::vector<double>& sn,
                 const std::vector<double>& u, const std::vector<double>& v) {
  SideFit f;
  const int m = static_cast<int>(u.size());
  if (m < kMinSidePoints) return f;
  for (int terms = 3; terms >= 1; --terms) {
    if (m <= terms) continue;
    Eigen::MatrixXd x(m, terms);
    Eigen::VectorXd bu(m), bv(m);
    for (int i = 0; i < m; ++i) {
      x(i, 0) = 1.0;
      if (terms > 1) x(i, 1) = st[i];
      if (terms > 2) x(i, 2) = sn[i];
      bu[i] = u[i];
      bv[i] = v[i];
    }
    const Eigen::MatrixXd xtx = x.transpose() * x;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(xtx);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-9)) continue;
    const Eigen::VectorXd cu = ldlt.solve(x.transpose() * bu);
    const Eigen::VectorXd cv = ldlt.solve(x.transpose() * bv);
    const double dof = m - terms;
    const double s2u = (x * cu - bu).squaredNorm() / dof;
    const double s2v = (x * cv - bv).squaredNorm() / dof;
    const Eigen::MatrixXd inverse = ldlt.solve(Eigen::MatrixXd::Identity(terms, terms));
    f.ok = true;
    f.u = cu[0];
    f.v = cv[0];
    f.sd_u = std::sqrt(std::max(0.0, s2u * inverse(0, 0)));
    f.sd_v = std::sqrt(std::max(0.0, s2v * inverse(0, 0)));
    return f;
  }
  return f;
}

double point_to_polyline(double x, double y, const CrackPath& path) {
  const auto& p = path.vertices;
  if (p.empty()) return 1e300;
  double best = std::hypot(x - p[0].x_px, y - p[0].y_px);
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double ax = p[i - 1].x_px, ay = p[i - 1].y_px;
    const double dx = p[i].x_px - ax, dy = p[i].y_px - ay;
    const double l2 = dx * dx + dy * dy;
    const double t = l2 > 0.0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(x - ax - t * dx, y - ay - t * dy));
  }
  return best;
}

}  // namespace

double mean_path_distance(const CrackPath& a, const CrackPath& b) {
  if (a.vertices.empty()) return 1e300;
  double sum = 0.0;
  for (const CrackVertex& v : a.vertices) sum += point_to_polyline(v.x_px, v.y_px, b);
  return sum / a.vertices.size();
}

double max_path_distance(const CrackPath& a, const CrackPath& b) {
  double worst = 0.0;
  for (const CrackVertex& v : a.vertices) {
    worst = std::max(worst, point_to_polyline(v.x_px, v.y_px, b));
  }
  return a.vertices.empty() ? 1e300 : worst;
}

std::vector<CrackPath> measure_cracks(const Grid& grid,
                                      const std::vector<std::optional<Displacement>>& point,
                                      const std::vector<CrackSite>& sites, int subset_radius_px,
                                      const CrackOptions& options) {
  std::string error;
  if (!options.validate(&error)) throw std::invalid_argument("crack options: " + error);
  if (point.size() != grid.size()) {
    throw std::invalid_argument("measure_cracks: one displacement per grid point expected");
  }
  const double spacing = grid.spacing_px;
  const double link =
      options.link_distance_px > 0.0 ? options.link_distance_px : 2.0 * spacing + 1.0;
  const double vertex_step = options.vertex_spacing_px > 0.0 ? options.vertex_spacing_px : spacing;
  const double reach = options.side_reach_px > 0.0 ? options.side_reach_px : 2.0 * subset_radius_px;
  const double cos_link = std::cos(options.link_angle_deg * kPi / 180.0);
  const std::size_t m = sites.size();
  DisjointSets sets(m);
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = a + 1; b < m; ++b) {
      const double d = std::hypot(sites[a].x_px - sites[b].x_px, sites[a].y_px - sites[b].y_px);
      const double c =
          std::abs(sites[a].normal_x * sites[b].normal_x + sites[a].normal_y * sites[b].normal_y);
      if (d <= link && c >= cos_link) sets.join(static_cast<int>(a), static_cast<int>(b));
    }
  }
  std::vector<std::vector<int>> groups(m);
  for (std::size_t a = 0; a < m; ++a) groups[sets.find(static_cast<int>(a))].push_back(a);
  std::vector<CrackPath> paths;
  for (const std::vector<int>& g : groups) {
    if (static_cast<int>(g.size()) < options.min_sites) continue;
    // Principal direction of the sites' positions; the path runs along it (x increasing, or y
    // increasing for a path along y).
    double mx = 0, my = 0;
    for (int i : g) {
      mx += sites[i].x_px;
      my += sites[i].y_px;
    }
    mx /= g.size();
    my /= g.size();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int i : g) {
      const Eigen::Vector2d d(sites[i].x_px - mx, sites[i].y_px - my);
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    Eigen::Vector2d t = eig.eigenvectors().col(1);
    if (g.size() < 2 || !(eig.eigenvalues()[1] > 0.0)) {  // one site: along its line
      t = Eigen::Vector2d(-sites[g[0]].normal_y, sites[g[0]].normal_x);
    }
    if (t.x() < -1e-12 || (std::abs(t.x()) <= 1e-12 && t.y() < 0)) t = -t;
    std::vector<std::pair<double, int>> along;
    for (int i : g)
      along.emplace_back((sites[i].x_px - mx) * t.x() + (sites[i].y_px - my) * t.y(), i);
    std::sort(along.begin(), along.end());
    CrackPath path;
    path.sites = static_cast<int>(g.size());
    const double s0 = along.front().first;
    std::size_t i = 0;
    while (i < along.size()) {
      const int bin = static_cast<int>(std::floor((along[i].first - s0) / vertex_step));
      double sx = 0, sy = 0;
      int count = 0;
      while (i < along.size() &&
             static_cast<int>(std::floor((along[i].first - s0) / vertex_step)) == bin) {
        sx += sites[along[i].second].x_px;
        sy += sites[along[i].second].y_px;
        ++count;
        ++i;
      }
      CrackVertex v;
      v.x_px = sx / count;
      v.y_px = sy / count;
      path.vertices.push_back(v);
    }
    const std::size_t nv = path.vertices.size();
    for (std::size_t k = 0; k < nv; ++k) {
      double tx = t.x(), ty = t.y();
      if (nv > 1) {
        const CrackVertex& a = path.vertices[k == 0 ? 0 : k - 1];
        const CrackVertex& b = path.vertices[k + 1 == nv ? nv - 1 : k + 1];
        const double l = std::hypot(b.x_px - a.x_px, b.y_px - a.y_px);
        if (l > 0.0) {
          tx = (b.x_px - a.x_px) / l;
          ty = (b.y_px - a.y_px) / l;
        }
      }
      path.vertices[k].tangent_x = tx;
      path.vertices[k].tangent_y = ty;
      if (k > 0) {
        path.length_px += std::hypot(path.vertices[k].x_px - path.vertices[k - 1].x_px,
                                     path.vertices[k].y_px - path.vertices[k - 1].y_px);
      }
    }
    // The two sides' fields at each vertex.
    const int w = static_cast<int>(std::ceil(reach / spacing)) + 1;
    for (CrackVertex& v : path.vertices) {
      const double nx = -v.tangent_y, ny = v.tangent_x;
      std::vector<double> st[2], sn[2], su[2], sv[2];
      const int i0 = static_cast<int>(std::lround(v.x_px / spacing));
      const int j0 = static_cast<int>(std::lround(v.y_px / spacing));
      for (int dj = -w; dj <= w; ++dj) {
        for (int di = -w; di <= w; ++di) {
          const auto q = grid.point_at(i0 + di, j0 + dj);
          if (!q || !point[*q]) continue;
          const double dx = grid.x_px[*q] - v.x_px, dy = grid.y_px[*q] - v.y_px;
          const double a = dx * v.tangent_x + dy * v.tangent_y, b = dx * nx + dy * ny;
          if (std::abs(a) > 0.5 * reach || std::abs(b) > reach || std::abs(b) < kSideGapPx)
            continue;
          // Closer to another part of the path than to this vertex's line: not this side.
          if (point_to_polyline(grid.x_px[*q], grid.y_px[*q], path) < kSideGapPx) continue;
          const int side = b > 0.0 ? 0 : 1;  // 0: left (the normal's side)
          st[side].push_back(a);
          sn[side].push_back(b);
          su[side].push_back(point[*q]->u);
          sv[side].push_back(point[*q]->v);
        }
      }
      const SideFit left = fit_side(st[0], sn[0], su[0], sv[0]);
      const SideFit right = fit_side(st[1], sn[1], su[1], sv[1]);
      if (!left.ok || !right.ok) continue;
      const double ju = left.u - right.u, jv = left.v - right.v;
      const double su2 = left.sd_u * left.sd_u + right.sd_u * right.sd_u;
      const double sv2 = left.sd_v * left.sd_v + right.sd_v * right.sd_v;
      v.measured = true;
      v.opening_px = ju * nx + jv * ny;
      v.sliding_px = ju * v.tangent_x + jv * v.tangent_y;
      v.opening_sd_px = std::sqrt(nx * nx * su2 + ny * ny * sv2);
      v.sliding_sd_px =
          std::sqrt(v.tangent_x * v.tangent_x * su2 + v.tangent_y * v.tangent_y * sv2);
      const double jump = std::hypot(v.opening_px, v.sliding_px);
      if (jump > path.max_jump_px) {
        path.max_jump_px = jump;
        path.max_jump_sd_px = std::hypot(v.opening_sd_px, v.sliding_sd_px);
      }
    }
    paths.push_back(std::move(path));
  }
  std::sort(paths.begin(), paths.end(), [](const CrackPath& a, const CrackPath& b) {
    return a.vertices.front().x_px != b.vertices.front().x_px
               ? a.vertices.front().x_px < b.vertices.front().x_px
               : a.vertices.front().y_px < b.vertices.front().y_px;
  });
  return paths;
}

CrackTracker::CrackTracker(const Grid& grid, int subset_radius_px, const CrackOptions& options)
    : options_(options) {
  std::string error;
  if (!options.validate(&error)) throw std::invalid_argument("crack options: " + error);
  match_distance_px_ = options.match_distance_px > 0.0
                           ? options.match_distance_px
                           : 2.0 * grid.spacing_px + 0.5 * subset_radius_px;
}

std::vector<int> CrackTracker::add(int frame, double time_s, const std::vector<CrackPath>& paths) {
  std::vector<int> ids(paths.size(), 0);
  std::vector<int> order(paths.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return paths[a].length_px > paths[b].length_px; });
  std::vector<unsigned char> taken(tracks_.size(), 0);
  for (int p : order) {
    int best = -1;
    double best_distance = match_distance_px_;
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      if (taken[t]) continue;
      const CrackPath& last = tracks_[t].history.back().path;
      const double d =
          0.5 * (mean_path_distance(paths[p], last) + mean_path_distance(last, paths[p]));
      if (d <= best_distance) {
        best_distance = d;
        best = static_cast<int>(t);
      }
    }
    if (best < 0) {
      CrackTrack track;
      track.id = static_cast<int>(tracks_.size()) + 1;
      track.first_frame = frame;
      tracks_.push_back(std::move(track));
      taken.push_back(0);
      best = static_cast<int>(tracks_.size()) - 1;
    }
    taken[best] = 1;
    CrackTrack& track = tracks_[best];
    track.history.push_back({frame, time_s, paths[p]});
    ids[p] = track.id;
    if (!track.initiation_frame) {
      const double threshold = std::max(options_.initiation_sigma * paths[p].max_jump_sd_px,
                                        options_.min_initiation_jump_px);
      if (paths[p].max_jump_px > threshold) {
        track.initiation_frame = frame;
        if (std::isfinite(time_s)) track.initiation_time_s = time_s;
        track.threshold_px = threshold;
      }
    }
  }
  return ids;
}

}  // namespace kolsky::dic
