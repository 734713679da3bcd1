#include "discontinuity.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>
#include <cstdio>
#include <cstdlib>

namespace kolsky::dic::detail {
namespace {

// Subset splitting after Poissant and Barthelat (2010): a subset that straddles a crack is cut
// along the crack and correlated on its centre's side only. Here the two sides' motions come
// from the clean neighbours (subsets that do not straddle: residual at the noise level), the
// line from the subset's own pixels (the line that best separates the pixels each side's motion
// explains), and every refit is verified (residual at the noise level, closer to its own side's
// motion than to the other's) before it counts as valid.

// Neighbours' displacements carried to the point that differ by less than this show no jump a
// compromise fit could be wrong by more than the silent-error bound of 0.1 px.
constexpr double kMinJumpPx = 0.1;
// Clean points are checked for neighbours straddling a jump only above this fraction of the
// frame's noise level (squared): a subset that straddles even a faint jump fits a little worse
// than the noise (1.9 on the sweep's tips), while most of an intact field lies below.
constexpr double kSpreadCheckRatio = 0.0;
// A suspect with one-sided neighbours stays valid when it agrees with them within this.
constexpr double kAgreePx = 0.1;
// The jump measured across a split agrees with the neighbours' within this fraction of the
// neighbours' jump (plus 0.05 px).
constexpr double kJumpConsistency = 0.5;
// Each side of a split is fitted on at least this fraction of the full circle to measure the
// jump (the centre's side needs Options::min_subset_fraction to count as a result).
constexpr double kMinSideFraction = 0.1;
// ... or within this many RMS scatters of the neighbours' motions within a side, when that is
// the larger (strong strain gradients carry a neighbour's motion less exactly).
constexpr double kScatterAgree = 2.0;
// Two sides of the neighbours' motions are real when their means lie this many within-side
// RMS scatters apart.
constexpr double kSideSeparation = 4.0;
// A subset with no line inside it keeps its fit when that lies within this of one side's
// motion (the carried motions scatter by a few hundredths of a pixel per subset radius) and
// not within this half-width of the middle of the segment between the two sides' motions.
constexpr double kOneSideAgreePx = 0.15;
constexpr double kCompromiseHalfWidth = 0.2;
// A point recovered without a split agrees with its neighbours within this (the bound on a
// silent error of issue 22).
constexpr double kRecoverAgreePx = 0.1;
// A split refit lies within this fraction of the jump (plus kSplitAgreeOffsetPx) of its own
// side's motion.
constexpr double kSplitAgreeFraction = 0.3;
constexpr double kSplitAgreeOffsetPx = 0.05;
// The neighbours' side labels are spatially separated when the discriminant classifies at
// least this fraction of them; a centre this far from its zero line has a sure side.
constexpr double kSpatialAgreement = 0.9;
constexpr double kSpatialSideSurePx = 3.0;
// A centre closer than this to the line has no side.
constexpr double kCentreOnLinePx = 1.5;
// Without clean neighbours a suspect stays valid only below this multiple of the noise level.
constexpr double kLoneSuspectRatio = 4.0;
// Line search: directions every 5 degrees, positions in 0.5 px bins.
constexpr int kLineAngles = 72;
constexpr double kLineBinPx = 0.5;
// A split must move at least this many pixels to the other side, and lower the residual sum by
// at least this many noise variances per pixel moved.
constexpr int kMinSplitPixels = 10;
constexpr double kMinGainPerPixel = 0.25;
// The line's position is uncertain over the cuts whose cost is within this many noise
// variances of the best one; the centre must lie outside that band by kCentreOnLinePx, and the
// kept pixels outside it by the margin.
constexpr double kLineBandNoise = 8.0;

struct Prediction {
  int point = -1;
  double distance = 0.0;  // from the candidate, px
  ShapeParameters p;      // the neighbour's solution carried to the candidate's centre
};

ShapeParameters carried(const ShapeParameters& p, double dx, double dy) {
  ShapeParameters q = p;
  q.u += p.ux * dx + p.uy * dy;
  q.v += p.vx * dx + p.vy * dy;
  return q;
}

double gap(const ShapeParameters& a, const ShapeParameters& b) {
  return std::hypot(a.u - b.u, a.v - b.v);
}

bool is_candidate_status(PointStatus s) {
  return s == PointStatus::not_converged || s == PointStatus::low_correlation ||
         s == PointStatus::discontinuity || s == PointStatus::not_reached;
}

// What the pass decides for one candidate.
struct Decision {
  enum class Kind { keep, set_valid, invalidate } kind = Kind::keep;
  PointSolution solution;
  bool split = false;
  bool has_site = false;
  CrackSite site;
};

// Where the candidate's centre lies relative to the crack as the neighbours' positions place
// it: the least-squares linear discriminant of the neighbours' side labels (+1 for side B, -1
// for A) over their positions, whose zero line estimates the crack.
struct SpatialSide {
  bool reliable = false;     // the discriminant separates the two sides' neighbours
  int side = 0;              // 0: A, 1: B
  double distance_px = 0.0;  // from the centre to the estimated crack line
};

struct Line {
  double nx = 1.0, ny = 0.0;  // the direction s is measured along
  double cut = 0.0;           // side A: s < cut
  // The cuts along (nx, ny) whose cost is within kLineBandNoise noise variances of the best:
  // where the crack may lie.
  double band_lo = 0.0, band_hi = 0.0;
  double gain = 0.0;  // residual sum lowered, grey^2
  // How much worse the best line is that puts the centre on the other side (grey^2): the
  // evidence for the centre's side.
  double side_margin = 0.0;
  int moved = 0;  // pixels on the smaller side
  bool found = false;
};

class Pass {
 public:
  Pass(const ReferenceData& ref, const BSplineImage& deformed, const Grid& grid, const Options& o,
       const Field& field, const std::vector<unsigned char>& clean, double noise2)
      : ref_(ref),
        deformed_(deformed),
        grid_(grid),
        o_(o),
        field_(field),
        clean_(clean),
        noise2_(noise2) {
    neighbour_step_ = std::max(1, o.subset_radius_px / (2 * grid.spacing_px));
    spread_step_ = std::max(1, o.subset_radius_px / grid.spacing_px);
    margin_ = o.discontinuity_margin_px > 0.0
                  ? o.discontinuity_margin_px
                  : (o.interpolation == Interpolation::bicubic ? 2.0 : 3.0);
  }

  // The spread of the clean neighbours' displacements carried to point k: the larger over u
  // and v of the range between their 10th and 90th percentiles (robust to the odd outlier,
  // which a smooth field's carried predictions have). Above kMinJumpPx the neighbours straddle
  // a jump that at least a tenth of them see from each side.
  double spread(int k, std::vector<double>& us, std::vector<double>& vs) const {
    return spread(k, neighbour_step_, us, vs);
  }
  // The same over the neighbours sampled every `step` lattice steps.
  double spread(int k, int step, std::vector<double>& us, std::vector<double>& vs) const {
    us.clear();
    vs.clear();
    double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
    for_each_neighbour(k, step, [&](int, double, const ShapeParameters& p) {
      us.push_back(p.u);
      vs.push_back(p.v);
      lo_u = std::min(lo_u, p.u);
      hi_u = std::max(hi_u, p.u);
      lo_v = std::min(lo_v, p.v);
      hi_v = std::max(hi_v, p.v);
    });
    if (us.size() < 2) return 0.0;
    // The full range bounds the 10-90 % range: a smooth field is done without the selection.
    const double full_range = std::max(hi_u - lo_u, hi_v - lo_v);
    if (full_range < kMinJumpPx) return full_range;
    auto range = [](std::vector<double>& x) {
      const std::size_t lo = x.size() / 10, hi = x.size() - 1 - x.size() / 10;
      std::nth_element(x.begin(), x.begin() + lo, x.end());
      const double low = x[lo];
      std::nth_element(x.begin(), x.begin() + hi, x.end());
      return x[hi] - low;
    };
    return std::max(range(us), range(vs));
  }

  Decision decide(int k, Workspace& ws) const {
    Decision d;
    const std::vector<Prediction> around = predictions(k);
    const auto& own = field_.solution[k];
    if (around.empty()) {
      if (own && own->residual_grey * own->residual_grey > kLoneSuspectRatio * noise2_) {
        d.kind = Decision::Kind::invalidate;
      }
      return d;
    }
    // The extent of the predictions along u and v; below kMinJumpPx the neighbours see one
    // side only.
    std::size_t ia = 0, ib = 0;
    double widest = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      std::size_t lo = 0, hi = 0;
      auto at = [&](std::size_t a) { return axis == 0 ? around[a].p.u : around[a].p.v; };
      for (std::size_t a = 1; a < around.size(); ++a) {
        if (at(a) < at(lo)) lo = a;
        if (at(a) > at(hi)) hi = a;
      }
      if (at(hi) - at(lo) > widest) {
        widest = at(hi) - at(lo);
        ia = lo;
        ib = hi;
      }
    }
    if (widest < kMinJumpPx) return one_sided(k, around, ws);
    {
      std::vector<double> us, vs;
      if (spread(k, us, vs) < kMinJumpPx) return one_sided(k, around, ws);
    }
    // Two sides by 2-means on the predicted displacement, started from the extreme pair; each
    // side is represented by its member nearest the candidate.
    double cu[2] = {around[ia].p.u, around[ib].p.u}, cv[2] = {around[ia].p.v, around[ib].p.v};
    std::vector<int> side(around.size(), 0);
    for (int round = 0; round < 4; ++round) {
      double su[2] = {0, 0}, sv[2] = {0, 0};
      int n[2] = {0, 0};
      for (std::size_t a = 0; a < around.size(); ++a) {
        const double d0 = std::hypot(around[a].p.u - cu[0], around[a].p.v - cv[0]);
        const double d1 = std::hypot(around[a].p.u - cu[1], around[a].p.v - cv[1]);
        side[a] = d1 < d0 ? 1 : 0;
        su[side[a]] += around[a].p.u;
        sv[side[a]] += around[a].p.v;
        ++n[side[a]];
      }
      for (int c = 0; c < 2; ++c) {
        if (n[c] == 0) return one_sided(k, around, ws);
        cu[c] = su[c] / n[c];
        cv[c] = sv[c] / n[c];
      }
    }
    // Whether the two sides stand apart from the scatter within them (2-means splits any cloud
    // in two: a unimodal one at about 2.7 times its within-side scatter). Where they do not
    // (motions that vary continuously, as near a crack tip) the split is still tried, but a
    // subset without a line inside it is then not judged a compromise.
    bool distinct = false;
    double within = 0.0;
    {
      for (std::size_t a = 0; a < around.size(); ++a) {
        const double du = around[a].p.u - cu[side[a]], dv = around[a].p.v - cv[side[a]];
        within += du * du + dv * dv;
      }
      within = std::sqrt(within / around.size());
      const double separation = std::hypot(cu[1] - cu[0], cv[1] - cv[0]);
      distinct = separation >= kSideSeparation * within;
    }
    // Each side is represented by its member nearest the candidate among those in the side's
    // outer half along the line joining the two means: subsets near the crack that fit as
    // compromises lie between the sides and are passed over.
    const double ax = cu[1] - cu[0], ay = cv[1] - cv[0];
    std::vector<double> along[2];
    for (std::size_t a = 0; a < around.size(); ++a) {
      along[side[a]].push_back(around[a].p.u * ax + around[a].p.v * ay);
    }
    double median[2];
    for (int c = 0; c < 2; ++c) {
      std::nth_element(along[c].begin(), along[c].begin() + along[c].size() / 2, along[c].end());
      median[c] = along[c][along[c].size() / 2];
    }
    const Prediction* rep[2] = {nullptr, nullptr};
    for (std::size_t a = 0; a < around.size(); ++a) {
      const int c = side[a];
      const double t = around[a].p.u * ax + around[a].p.v * ay;
      const bool outer = c == 0 ? t <= median[0] : t >= median[1];
      const Prediction*& r = rep[c];
      if (outer && (!r || around[a].distance < r->distance)) r = &around[a];
    }
    const SpatialSide where = spatial_side(k, around, side);
    return split(k, rep[0]->p, rep[1]->p, distinct, within, where, ws);
  }

  // The linear discriminant of side[] over the positions of `around` relative to k's centre.
  SpatialSide spatial_side(int k, const std::vector<Prediction>& around,
                           const std::vector<int>& side) const {
    SpatialSide out;
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    const double xc = grid_.x_px[k], yc = grid_.y_px[k];
    for (std::size_t i = 0; i < around.size(); ++i) {
      const int q = around[i].point;
      const Eigen::Vector3d row(1.0, grid_.x_px[q] - xc, grid_.y_px[q] - yc);
      a += row * row.transpose();
      b += row * (side[i] == 1 ? 1.0 : -1.0);
    }
    const Eigen::Vector3d w = a.ldlt().solve(b);
    const double slope = std::hypot(w[1], w[2]);
    if (!w.allFinite() || !(slope > 0.0)) return out;
    int agree = 0;
    for (std::size_t i = 0; i < around.size(); ++i) {
      const int q = around[i].point;
      const double f = w[0] + w[1] * (grid_.x_px[q] - xc) + w[2] * (grid_.y_px[q] - yc);
      agree += (f > 0.0) == (side[i] == 1);
    }
    out.reliable = agree >= kSpatialAgreement * around.size();
    out.side = w[0] > 0.0 ? 1 : 0;
    out.distance_px = std::abs(w[0]) / slope;
    return out;
  }

  int spread_step() const { return spread_step_; }

  std::vector<Prediction> predictions(int k) const {
    std::vector<Prediction> out;
    for_each_neighbour(k, [&](int q, double distance, const ShapeParameters& p) {
      out.push_back({q, distance, p});
    });
    return out;
  }

 private:
  // Calls visit(q, distance, carried solution) for the clean neighbours q of k in its region
  // within 2 R + spacing, sampled every `neighbour_step_` lattice steps (about R / 2 apart: a
  // side of a crack is seen by several of them, and the work per point does not grow as the
  // grid is made finer), or every `step`.
  template <class Visit>
  void for_each_neighbour(int k, Visit&& visit) const {
    for_each_neighbour(k, neighbour_step_, visit);
  }
  template <class Visit>
  void for_each_neighbour(int k, int step, Visit&& visit) const {
    const double reach = 2.0 * o_.subset_radius_px + grid_.spacing_px;
    const int w = static_cast<int>(std::ceil(reach / grid_.spacing_px)) / step * step;
    const int i0 = grid_.lattice_i[k], j0 = grid_.lattice_j[k];
    const double xc = grid_.x_px[k], yc = grid_.y_px[k];
    for (int dj = -w; dj <= w; dj += step) {
      for (int di = -w; di <= w; di += step) {
        const auto q = grid_.point_at(i0 + di, j0 + dj);
        if (!q || *q == k || !clean_[*q] || grid_.region[*q] != grid_.region[k]) continue;
        const double dx = xc - grid_.x_px[*q], dy = yc - grid_.y_px[*q];
        const double d2 = dx * dx + dy * dy;
        if (d2 > reach * reach) continue;
        visit(*q, std::sqrt(d2), carried(field_.solution[*q]->p, dx, dy));
      }
    }
  }

  bool residual_clean(const PointSolution& s) const {
    return s.residual_grey * s.residual_grey <= o_.straddle_residual_ratio * noise2_;
  }

  // The neighbours agree: keep the point if it agrees with them, else refit it from the
  // nearest one on its whole subset.
  Decision one_sided(int k, const std::vector<Prediction>& around, Workspace& ws) const {
    Decision d;
    const Prediction* nearest = &around.front();
    double mu = 0.0, mv = 0.0;
    for (const Prediction& a : around) {
      if (a.distance < nearest->distance) nearest = &a;
      mu += a.p.u;
      mv += a.p.v;
    }
    mu /= around.size();
    mv /= around.size();
    const auto& own = field_.solution[k];
    if (own && std::hypot(own->p.u - mu, own->p.v - mv) <= kAgreePx) return d;
    // The truncation found a discontinuity inside this subset: a whole-subset refit would
    // include it.
    if (!own && field_.status[k] == PointStatus::discontinuity) return d;
    subset_pixels(ref_, grid_.x_px[k], grid_.y_px[k], o_, ws);
    if (ws.dx.size() < o_.min_subset_fraction * ref_.circle_dx.size() || ws.dx.size() < 6) {
      if (own) d.kind = Decision::Kind::invalidate;
      return d;
    }
    const SubsetOutcome r =
        solve_pixels(ref_, deformed_, grid_.x_px[k], grid_.y_px[k], nearest->p, o_, ws);
    const bool good = r.status == PointStatus::valid && residual_clean(r.solution) &&
                      std::hypot(r.solution.p.u - mu, r.solution.p.v - mv) <= kRecoverAgreePx;
    if (good) {
      d.kind = Decision::Kind::set_valid;
      d.solution = r.solution;
      d.solution.truncated_at_roi = !ref_.interior.at<unsigned char>(grid_.y_px[k], grid_.x_px[k]);
    } else if (own && !residual_clean(*own)) {
      // Above the noise level and apart from neighbours that see no jump: not to be trusted.
      d.kind = Decision::Kind::invalidate;
    }
    return d;
  }

  // Residuals (grey levels) of the subset's pixels under the motion p, with the ZNSSD's
  // normalisation (zero mean, the reference's spread). False when a sample leaves the image.
  bool residuals(int xc, int yc, const ShapeParameters& p, const Workspace& ws,
                 std::vector<double>& r) const {
    const std::size_t n = ws.dx.size();
    r.resize(n);
    double fm = 0.0, gm = 0.0;
    std::vector<double> g(n);
    for (std::size_t q = 0; q < n; ++q) {
      const double dx = ws.dx[q], dy = ws.dy[q];
      const double x = xc + p.u + (1.0 + p.ux) * dx + p.uy * dy;
      const double y = yc + p.v + p.vx * dx + (1.0 + p.vy) * dy;
      if (!deformed_.inside(x, y)) return false;
      g[q] = deformed_.value(x, y);
      r[q] = ref_.f.at<double>(yc + ws.dy[q], xc + ws.dx[q]);
      fm += r[q];
      gm += g[q];
    }
    fm /= n;
    gm /= n;
    double ff = 0.0, gg = 0.0;
    for (std::size_t q = 0; q < n; ++q) {
      ff += (r[q] - fm) * (r[q] - fm);
      gg += (g[q] - gm) * (g[q] - gm);
    }
    if (!(gg > 0.0)) return false;
    const double scale = std::sqrt(ff / gg);
    for (std::size_t q = 0; q < n; ++q) r[q] = (r[q] - fm) - scale * (g[q] - gm);
    return true;
  }

  // The straight line through the subset that best separates the pixels motion A explains
  // from those motion B explains: minimises sum_{s < cut} rA^2 + sum_{s >= cut} rB^2 over
  // directions and cuts (cumulative sums over bins of s).
  Line best_line(const Workspace& ws, const std::vector<double>& ra,
                 const std::vector<double>& rb) const {
    const double radius = o_.subset_radius_px;
    const int bins = static_cast<int>(std::ceil(2.0 * radius / kLineBinPx)) + 1;
    std::vector<double> cost(bins);
    std::vector<int> moved(bins);
    double sum_a = 0.0, sum_b = 0.0;
    for (std::size_t q = 0; q < ra.size(); ++q) {
      sum_a += ra[q] * ra[q];
      sum_b += rb[q] * rb[q];
    }
    // cost[c], moved[c]: the cut between bins c - 1 and c (s = -R + c * bin).
    auto costs = [&](double nx, double ny) {
      std::vector<double> hist(bins, 0.0);
      std::vector<int> count(bins, 0);
      for (std::size_t q = 0; q < ra.size(); ++q) {
        const double s = nx * ws.dx[q] + ny * ws.dy[q];
        const int b = std::clamp(static_cast<int>((s + radius) / kLineBinPx), 0, bins - 1);
        hist[b] += ra[q] * ra[q] - rb[q] * rb[q];
        ++count[b];
      }
      const int total = static_cast<int>(ra.size());
      double cumulative = 0.0;
      int below = 0;
      cost[0] = sum_b;
      moved[0] = 0;
      for (int c = 1; c < bins; ++c) {
        cumulative += hist[c - 1];
        below += count[c - 1];
        cost[c] = sum_b + cumulative;
        moved[c] = std::min(below, total - below);
      }
    };
    Line best;
    double best_cost = std::min(sum_a, sum_b);
    // Best costs with the centre (s = 0) on side A (cut > 0) and on side B (cut <= 0); the
    // single motions count as such (all pixels A: the centre on A).
    double best_centre_a = sum_a, best_centre_b = sum_b;
    for (int a = 0; a < kLineAngles; ++a) {
      const double theta = 2.0 * M_PI * a / kLineAngles;
      const double nx = std::cos(theta), ny = std::sin(theta);
      costs(nx, ny);
      for (int c = 1; c < bins; ++c) {
        if (moved[c] < kMinSplitPixels) continue;
        double& side_best = -radius + c * kLineBinPx > 0.0 ? best_centre_a : best_centre_b;
        side_best = std::min(side_best, cost[c]);
        if (!(cost[c] < best_cost)) continue;
        best_cost = cost[c];
        best.found = true;
        best.nx = nx;
        best.ny = ny;
        best.cut = -radius + c * kLineBinPx;
        best.moved = moved[c];
      }
    }
    best.gain = std::min(sum_a, sum_b) - best_cost;
    best.side_margin = std::abs(best_centre_a - best_centre_b);
    if (!best.found) return best;
    costs(best.nx, best.ny);
    const int at = static_cast<int>(std::lround((best.cut + radius) / kLineBinPx));
    const double tolerance = best_cost + kLineBandNoise * noise2_;
    int lo = at, hi = at;
    while (lo > 0 && cost[lo - 1] <= tolerance) --lo;
    while (hi + 1 < bins && cost[hi + 1] <= tolerance) ++hi;
    best.band_lo = -radius + lo * kLineBinPx;
    best.band_hi = -radius + hi * kLineBinPx;
    return best;
  }

  // No crack inside the subset: it belongs to one side. Keep the fit unless it is a
  // compromise between two distinct sides (t, its position along the segment from A's motion
  // to B's, near the middle) or agrees with neither side (within kOneSideAgreePx at the noise
  // level, kAgreePx above it, or kScatterAgree times the RMS scatter of the neighbours' motions
  // within a side when that is larger: strong strain gradients carry less exactly).
  Decision one_side_of_two(const std::optional<PointSolution>& own, const ShapeParameters& pa,
                           const ShapeParameters& pb, bool distinct, double scatter,
                           const SpatialSide& where) const {
    Decision d;
    if (!own) return d;
    // The neighbours' positions put the centre on one side: a fit that follows the other side's
    // motion, or (for a subset the estimated crack crosses) strays from its own side's by more
    // than the silent-error bound, is not trusted.
    if (distinct && where.reliable && where.distance_px >= kSpatialSideSurePx) {
      const ShapeParameters& mine = where.side == 1 ? pb : pa;
      const ShapeParameters& other = where.side == 1 ? pa : pb;
      const double to_mine = gap(own->p, mine);
      if (!(to_mine < gap(own->p, other)) ||
          (where.distance_px < o_.subset_radius_px && to_mine > kRecoverAgreePx)) {
        d.kind = Decision::Kind::invalidate;
        return d;
      }
    }
    const double ju = pb.u - pa.u, jv = pb.v - pa.v;
    const double t = ((own->p.u - pa.u) * ju + (own->p.v - pa.v) * jv) / (ju * ju + jv * jv);
    const bool compromise = distinct && std::abs(t - 0.5) < kCompromiseHalfWidth;
    const double nearest = std::min(gap(own->p, pa), gap(own->p, pb));
    const double tolerance =
        std::max(residual_clean(*own) ? kOneSideAgreePx : kAgreePx, kScatterAgree * scatter);
    const bool agrees = nearest <= tolerance;
    if (compromise || !agrees) d.kind = Decision::Kind::invalidate;
    return d;
  }

  // IC-GN on the pixels of the subset with keep(s) for s = n . (dx, dy); nullopt when they are
  // fewer than `min_pixels` or the fit fails.
  template <class Keep>
  std::optional<PointSolution> fit_part(int xc, int yc, const std::vector<int>& all_dx,
                                        const std::vector<int>& all_dy, const Line& line,
                                        Keep&& keep, std::size_t min_pixels,
                                        const ShapeParameters& guess, Workspace& ws) const {
    ws.dx.clear();
    ws.dy.clear();
    for (std::size_t q = 0; q < all_dx.size(); ++q) {
      if (keep(line.nx * all_dx[q] + line.ny * all_dy[q])) {
        ws.dx.push_back(all_dx[q]);
        ws.dy.push_back(all_dy[q]);
      }
    }
    if (ws.dx.size() < min_pixels || ws.dx.size() < 6) return std::nullopt;
    const SubsetOutcome r = solve_pixels(ref_, deformed_, xc, yc, guess, o_, ws);
    if (r.status != PointStatus::valid) return std::nullopt;
    return r.solution;
  }

  Decision split(int k, const ShapeParameters& pa, const ShapeParameters& pb, bool distinct,
                 double scatter, const SpatialSide& where, Workspace& ws) const {
    Decision d;
    const int xc = grid_.x_px[k], yc = grid_.y_px[k];
    const auto& own = field_.solution[k];
    subset_pixels(ref_, xc, yc, o_, ws);
    const std::size_t full = ref_.circle_dx.size();
    std::vector<double> ra, rb;
    if (!residuals(xc, yc, pa, ws, ra) || !residuals(xc, yc, pb, ws, rb)) {
      return one_side_of_two(own, pa, pb, distinct, scatter, where);
    }
    const Line line = best_line(ws, ra, rb);
    if (!line.found || line.gain < kMinGainPerPixel * noise2_ * line.moved) {
      return one_side_of_two(own, pa, pb, distinct, scatter, where);
    }
    // Fit both sides of the line (side A: s < cut, from A's motion; B from B's), each kept
    // `margin_` clear of the band where the line may be, and measure the jump between their
    // fields at the line. A smooth field that two neighbours' motions merely bracket shows no
    // jump there, and the subset is left alone.
    const std::vector<int> all_dx = ws.dx, all_dy = ws.dy;
    const double lo = line.band_lo - margin_, hi = line.band_hi + margin_;
    const auto min_side = static_cast<std::size_t>(kMinSideFraction * full);
    const std::optional<PointSolution> fit_a = fit_part(
        xc, yc, all_dx, all_dy, line, [&](double s) { return s < lo; }, min_side, pa, ws);
    const std::optional<PointSolution> fit_b = fit_part(
        xc, yc, all_dx, all_dy, line, [&](double s) { return s > hi; }, min_side, pb, ws);
    const double fx = line.cut * line.nx, fy = line.cut * line.ny;  // the foot, from the centre
    const ShapeParameters at_a = carried(fit_a ? fit_a->p : pa, fx, fy);
    const ShapeParameters at_b = carried(fit_b ? fit_b->p : pb, fx, fy);
    // The jump must be there, and be the one the neighbours see (within kJumpConsistency of
    // its size): two noisy half-subset fits can disagree at a line where nothing jumps.
    const double jump = gap(at_a, at_b);
    const double seen_u = pb.u - pa.u, seen_v = pb.v - pa.v;
    const double mismatch = std::hypot(at_b.u - at_a.u - seen_u, at_b.v - at_a.v - seen_v);
    // With one side too small to fit, the neighbours' jump stands in for the measured one only
    // when their two sides are distinct.
    const bool measured = fit_a && fit_b;
    if (jump < kMinJumpPx || (!measured && !distinct)) {
      d.kind = Decision::Kind::keep;
      return d;
    }
    // A jump the neighbours' does not explain: the line is not the crack's, and the subset
    // is judged as one that holds none.
    if (mismatch > kJumpConsistency * std::hypot(seen_u, seen_v) + 0.05) {
      d = one_side_of_two(own, pa, pb, distinct, scatter, where);
      return d;
    }
    // Side A is s < cut; the centre (s = 0) is on A's side when cut > 0.
    const bool centre_on_a = line.cut > 0.0;
    d.has_site = true;
    CrackSite& site = d.site;
    site.point = k;
    site.x_px = xc + fx;
    site.y_px = yc + fy;
    site.normal_x = centre_on_a ? line.nx : -line.nx;
    site.normal_y = centre_on_a ? line.ny : -line.ny;
    site.jump_u_px = centre_on_a ? at_b.u - at_a.u : at_a.u - at_b.u;
    site.jump_v_px = centre_on_a ? at_b.v - at_a.v : at_a.v - at_b.v;
    d.kind = Decision::Kind::invalidate;
    // The centre (s = 0) must lie clear of the band where the line may be.
    if (line.band_lo - kCentreOnLinePx < 0.0 && 0.0 < line.band_hi + kCentreOnLinePx) {
      site.centre_on_line = true;
      return d;
    }
    const std::optional<PointSolution>& near = centre_on_a ? fit_a : fit_b;
    const ShapeParameters& mine = centre_on_a ? pa : pb;
    const ShapeParameters& other = centre_on_a ? pb : pa;
    if (!near || near->pixels < o_.min_subset_fraction * full || !residual_clean(*near) ||
        near->zncc < o_.min_correlation) {
      return d;
    }
    const double to_mine = gap(near->p, mine), to_other = gap(near->p, other);
    if (!(to_mine < to_other) ||
        to_mine > kSplitAgreeFraction * gap(mine, other) + kSplitAgreeOffsetPx) {
      return d;
    }
    d.kind = Decision::Kind::set_valid;
    d.split = true;
    d.solution = *near;
    d.solution.truncated_at_discontinuity = true;
    d.solution.truncated_at_roi = all_dx.size() < full;
    return d;
  }

  const ReferenceData& ref_;
  const BSplineImage& deformed_;
  const Grid& grid_;
  const Options& o_;
  const Field& field_;
  const std::vector<unsigned char>& clean_;
  double noise2_;
  double margin_ = 3.0;
  int neighbour_step_ = 1;
  // The spread check, run at every clean point, samples about R apart (still several
  // neighbours on each side of a jump within its reach of 2 R + spacing).
  int spread_step_ = 1;
};

}  // namespace

DiscontinuityPass resolve_discontinuities(const ReferenceData& ref, const BSplineImage& deformed,
                                          const Grid& grid, const Options& o, Field& field) {
  DiscontinuityPass out;
  const std::size_t n = grid.size();
  std::vector<double> levels;
  for (std::size_t k = 0; k < n; ++k) {
    if (field.solution[k]) levels.push_back(field.solution[k]->residual_grey);
  }
  if (levels.empty()) return out;
  std::nth_element(levels.begin(), levels.begin() + levels.size() / 2, levels.end());
  out.median_residual_grey = levels[levels.size() / 2];
  const double noise2 = out.median_residual_grey * out.median_residual_grey;
  std::vector<unsigned char> clean(n, 0);
  std::vector<int> candidates;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& s = field.solution[k];
    if (s) {
      clean[k] = s->residual_grey * s->residual_grey <= o.straddle_residual_ratio * noise2;
      if (!clean[k]) candidates.push_back(static_cast<int>(k));
    } else if (is_candidate_status(field.status[k])) {
      candidates.push_back(static_cast<int>(k));
    }
  }
  const Pass pass(ref, deformed, grid, o, field, clean, noise2);
  // Clean points whose clean neighbours straddle a jump are examined too: a subset that
  // straddles a faint jump (a crack near its tip) may fit at the noise level as a compromise.
  {
    std::vector<unsigned char> straddles(n, 0);
    const int points = static_cast<int>(n);
#pragma omp parallel num_threads(o.num_threads)
    {
      std::vector<double> us, vs;
#pragma omp for schedule(static, 64)
      for (int k = 0; k < points; ++k) {
        const auto& p = field.solution[k];
        if (clean[k] && p->residual_grey * p->residual_grey > kSpreadCheckRatio * noise2) {
          straddles[k] = pass.spread(k, pass.spread_step(), us, vs) > kMinJumpPx;
        }
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (straddles[k]) candidates.push_back(static_cast<int>(k));
    }
    std::sort(candidates.begin(), candidates.end());
  }
  out.candidates = static_cast<int>(candidates.size());
  std::vector<Decision> decisions(candidates.size());
  const int count = static_cast<int>(candidates.size());
#pragma omp parallel num_threads(o.num_threads)
  {
    Workspace ws;
#pragma omp for schedule(dynamic, 4)
    for (int c = 0; c < count; ++c) decisions[c] = pass.decide(candidates[c], ws);
  }
  for (int c = 0; c < count; ++c) {
    const int k = candidates[c];
    const Decision& d = decisions[c];
    if (d.has_site) out.sites.push_back(d.site);
    switch (d.kind) {
      case Decision::Kind::keep:
        break;
      case Decision::Kind::set_valid:
        if (!field.solution[k]) ++out.recovered;
        out.split += d.split;
        field.status[k] = PointStatus::valid;
        field.solution[k] = d.solution;
        break;
      case Decision::Kind::invalidate:
        if (field.solution[k]) ++out.invalidated;
        field.status[k] = PointStatus::discontinuity;
        field.solution[k].reset();
        break;
    }
  }
  return out;
}

}  // namespace kolsky::dic::detail
