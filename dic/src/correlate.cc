#include "kolsky/dic/correlate.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <sstream>
#include <stdexcept>

#include "discontinuity.h"
#include "icgn.h"

namespace kolsky::dic {

bool Options::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (subset_radius_px < 3) return fail("subset radius must be at least 3 px");
  if (spacing_px < 1) return fail("grid spacing must be at least 1 px");
  if (!(convergence_tolerance_px > 0.0)) return fail("convergence tolerance must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (!(min_correlation > -1.0 && min_correlation < 1.0)) {
    return fail("min_correlation (ZNCC cutoff) must lie in (-1, 1)");
  }
  if (!(min_subset_fraction > 0.0 && min_subset_fraction <= 1.0)) {
    return fail("min_subset_fraction must lie in (0, 1]");
  }
  if (seed_search_radius_px < 0) return fail("seed search radius must be >= 0");
  if (!(straddle_residual_ratio > 1.0)) return fail("straddle_residual_ratio must be > 1");
  if (!(discontinuity_margin_px >= 0.0 && discontinuity_margin_px < subset_radius_px)) {
    return fail("discontinuity_margin_px must lie in [0, subset radius)");
  }
  if (!(max_displacement_sd_px >= 0.0)) return fail("max_displacement_sd_px must be >= 0");
  if (num_threads < 1) return fail("num_threads must be at least 1");
  return true;
}

NcorrDefaults ncorr_defaults(int width_px, int height_px) {
  // MATLAB's round() rounds halves away from zero, as std::lround does.
  const double sum = static_cast<double>(width_px) + height_px;
  NcorrDefaults d;
  d.subset_radius_px = static_cast<int>(std::clamp(std::lround(sum / 2.0 / 35.0), 10L, 200L));
  const long ncorr_spacing = std::clamp(std::lround((sum - 400.0) / 2.0 / 400.0), 0L, 20L);
  d.spacing_px = static_cast<int>(ncorr_spacing) + 1;
  return d;
}

const char* status_name(PointStatus status) {
  switch (status) {
    case PointStatus::valid:
      return "valid";
    case PointStatus::not_reached:
      return "not_reached";
    case PointStatus::not_converged:
      return "not_converged";
    case PointStatus::low_correlation:
      return "low_correlation";
    case PointStatus::left_image:
      return "left_image";
    case PointStatus::too_few_pixels:
      return "too_few_pixels";
    case PointStatus::no_texture:
      return "no_texture";
    case PointStatus::discontinuity:
      return "discontinuity";
    case PointStatus::imprecise:
      return "imprecise";
  }
  return "unknown";
}

const char* termination_name(Termination t) {
  switch (t) {
    case Termination::success:
      return "success";
    case Termination::partial:
      return "partial";
    case Termination::no_valid_points:
      return "no_valid_points";
  }
  return "unknown";
}

std::optional<int> Grid::point_at(int i, int j) const {
  if (i < 0 || j < 0 || i >= nx || j >= ny) return std::nullopt;
  const int k = lattice_index[static_cast<std::size_t>(j) * nx + i];
  if (k < 0) return std::nullopt;
  return k;
}

Grid make_grid(const Roi& roi, int spacing_px) {
  Grid g;
  g.spacing_px = spacing_px;
  g.nx = (roi.mask.cols - 1) / spacing_px + 1;
  g.ny = (roi.mask.rows - 1) / spacing_px + 1;
  g.lattice_index.assign(static_cast<std::size_t>(g.nx) * g.ny, -1);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const int x = i * spacing_px, y = j * spacing_px;
      const int label = roi.labels.at<int>(y, x);
      if (label <= 0) continue;
      g.lattice_index[static_cast<std::size_t>(j) * g.nx + i] = static_cast<int>(g.x_px.size());
      g.x_px.push_back(x);
      g.y_px.push_back(y);
      g.region.push_back(label);
      g.lattice_i.push_back(i);
      g.lattice_j.push_back(j);
    }
  }
  return g;
}

std::size_t Field::valid_count() const {
  return static_cast<std::size_t>(std::count(status.begin(), status.end(), PointStatus::valid));
}

struct Correlator::Impl {
  Options options;
  Roi roi;
  Grid grid;
  detail::ReferenceData ref;
  cv::Mat reference32;
  std::vector<int> unit_of;                   // per point
  std::vector<std::vector<int>> unit_points;  // per unit
  std::vector<std::vector<int>> seed_candidates;
  std::vector<int> unit_order;  // largest unit first (the order threads take them in)
  // Per unit: the largest unit of its region (its "lead"), seeded first with a whole-image
  // search; the region's other units search near the lead's seed first.
  std::vector<int> unit_lead;

  void make_units();
  // `hint`: a converged solution at grid point `hint_point` (the region's lead seed, or the
  // unit's first seed when `reseeding`), searched around first: within two subset radii of
  // the displacement it predicts at the candidate (first-order extrapolation for a lead seed,
  // its displacement for a reseed), then over the whole image.
  bool seed_unit(const std::vector<int>& candidates, const BSplineImage& deformed,
                 const cv::Mat& deformed32, const Field* previous, const ShapeParameters* hint,
                 int hint_point, bool reseeding, detail::Workspace& ws, Field& field, int* tried,
                 int* seed) const;
  // Seed candidates among the points of `unit` not yet reached, spread a subset radius apart.
  std::vector<int> reseed_candidates(int unit, const std::vector<unsigned char>& visited) const;
};

void Correlator::Impl::make_units() {
  // Per region, split the points into kBandsPerRegion bands of rows with equal counts (fewer
  // for small regions, at least kMinPointsPerBand points each); each 4-connected part of a band
  // is one propagation unit with its own seed. The split does not depend on num_threads, and
  // units never touch each other's points, so the results are the same for any thread count;
  // the units are then shared out among the threads (dynamic schedule, largest first).
  std::vector<std::vector<int>> by_region;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto r = static_cast<std::size_t>(grid.region[k]);
    if (by_region.size() <= r) by_region.resize(r + 1);
    by_region[r].push_back(static_cast<int>(k));
  }
  std::vector<int> band(grid.size(), 0);
  constexpr int kMinPointsPerBand = 400;
  // Four bands keep two (or four) threads evenly loaded at the cost of four seeds per region.
  constexpr int kBandsPerRegion = 4;
  for (const auto& points : by_region) {
    if (points.empty()) continue;
    const int count = static_cast<int>(points.size());
    const int bands = std::clamp(count / kMinPointsPerBand, 1, kBandsPerRegion);
    for (int m = 0; m < count; ++m)
      band[points[m]] = static_cast<int>(static_cast<long long>(m) * bands / count);
  }
  unit_of.assign(grid.size(), -1);
  for (std::size_t start = 0; start < grid.size(); ++start) {
    if (unit_of[start] >= 0) continue;
    const int id = static_cast<int>(unit_points.size());
    unit_points.emplace_back();
    std::vector<int> stack{static_cast<int>(start)};
    unit_of[start] = id;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      unit_points[id].push_back(k);
      const int i = grid.lattice_i[k], j = grid.lattice_j[k];
      const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
      for (int m = 0; m < 4; ++m) {
        const auto q = grid.point_at(ni[m], nj[m]);
        if (!q || unit_of[*q] >= 0 || grid.region[*q] != grid.region[k] || band[*q] != band[k]) {
          continue;
        }
        unit_of[*q] = id;
        stack.push_back(*q);
      }
    }
  }
  // Seed candidates: given seeds in the unit first, then interior points nearest the centroid.
  seed_candidates.resize(unit_points.size());
  for (std::size_t u = 0; u < unit_points.size(); ++u) {
    const auto& pts = unit_points[u];
    double cx = 0, cy = 0;
    for (int k : pts) {
      cx += grid.x_px[k];
      cy += grid.y_px[k];
    }
    cx /= pts.size();
    cy /= pts.size();
    std::vector<int> order(pts);
    auto rank = [&](int k) {
      const double d = std::hypot(grid.x_px[k] - cx, grid.y_px[k] - cy);
      const bool interior = ref.interior.at<unsigned char>(grid.y_px[k], grid.x_px[k]) != 0;
      return d + (interior ? 0.0 : 1e9);
    };
    std::sort(order.begin(), order.end(), [&](int a, int b) { return rank(a) < rank(b); });
    // Spread the candidates: nearest, then points a subset radius or more from those chosen.
    std::vector<int> chosen;
    for (const cv::Point& s : options.seeds_px) {
      const int i = static_cast<int>(std::lround(static_cast<double>(s.x) / grid.spacing_px));
      const int j = static_cast<int>(std::lround(static_cast<double>(s.y) / grid.spacing_px));
      const auto q = grid.point_at(i, j);
      if (q && unit_of[*q] == static_cast<int>(u)) chosen.push_back(*q);
    }
    for (int k : order) {
      if (chosen.size() >= options.seeds_px.size() + 6) break;
      bool far = true;
      for (int c : chosen) {
        if (std::hypot(grid.x_px[k] - grid.x_px[c], grid.y_px[k] - grid.y_px[c]) <
            options.subset_radius_px) {
          far = false;
        }
      }
      if (far) chosen.push_back(k);
    }
    seed_candidates[u] = chosen;
  }
  unit_order.resize(unit_points.size());
  for (std::size_t u = 0; u < unit_points.size(); ++u) unit_order[u] = static_cast<int>(u);
  std::stable_sort(unit_order.begin(), unit_order.end(),
                   [&](int a, int b) { return unit_points[a].size() > unit_points[b].size(); });
  // The lead of a region is its first unit in unit_order (the largest).
  unit_lead.assign(unit_points.size(), -1);
  std::vector<int> lead_of_region;
  for (int u : unit_order) {
    const auto r = static_cast<std::size_t>(grid.region[unit_points[u].front()]);
    if (lead_of_region.size() <= r) lead_of_region.resize(r + 1, -1);
    if (lead_of_region[r] < 0) lead_of_region[r] = u;
    unit_lead[u] = lead_of_region[r];
  }
}

namespace {

constexpr int kMaxSeedRounds = 8;

// The whole-image search is split into this many stripes of score rows (fixed, so the result
// does not depend on the thread count), shared among the threads when not already inside a
// parallel region.
constexpr int kNccStripes = 4;

// Integer displacement of the reference square around (x, y) by normalised cross-correlation,
// searched within `radius` of (x + u0, y + v0) (radius 0: whole image, in kNccStripes stripes
// on `threads` threads).
std::optional<cv::Point> ncc_search(const cv::Mat& ref32, const cv::Mat& def32, int x, int y,
                                    int half, int u0, int v0, int radius, int threads) {
  const cv::Rect image(0, 0, ref32.cols, ref32.rows);
  const cv::Rect templ = cv::Rect(x - half, y - half, 2 * half + 1, 2 * half + 1) & image;
  cv::Rect search = radius > 0 ? cv::Rect(templ.x + u0 - radius, templ.y + v0 - radius,
                                          templ.width + 2 * radius, templ.height + 2 * radius) &
                                     image
                               : image;
  if (search.width < templ.width || search.height < templ.height || templ.area() < 16) {
    return std::nullopt;
  }
  // Score rows [r0, r1) of the search need the search rows [r0, r1 + templ.height - 1).
  const int score_rows = search.height - templ.height + 1;
  const int stripes = radius > 0 ? 1 : std::min(kNccStripes, score_rows);
  double stripe_best[kNccStripes];
  cv::Point stripe_loc[kNccStripes];
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (stripes > 1)
  for (int st = 0; st < stripes; ++st) {
    const int r0 = score_rows * st / stripes, r1 = score_rows * (st + 1) / stripes;
    const cv::Rect part(search.x, search.y + r0, search.width, r1 - r0 + templ.height - 1);
    cv::Mat score;
    cv::matchTemplate(def32(part), ref32(templ), score, cv::TM_CCOEFF_NORMED);
    double best = 0.0;
    cv::Point loc;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &loc);
    stripe_best[st] = best;
    stripe_loc[st] = cv::Point(loc.x, loc.y + r0);
  }
  double best = stripe_best[0];
  cv::Point loc = stripe_loc[0];
  for (int st = 1; st < stripes; ++st) {
    if (stripe_best[st] > best) {  // ties: the first in row order, as one search would
      best = stripe_best[st];
      loc = stripe_loc[st];
    }
  }
  if (!(best > 0.5)) return std::nullopt;
  return cv::Point(search.x + loc.x - templ.x, search.y + loc.y - templ.y);
}

}  // namespace

std::vector<int> Correlator::Impl::reseed_candidates(
    int unit, const std::vector<unsigned char>& visited) const {
  // Lattice distance of every unreached point from the visited ones (breadth-first); the
  // candidates are the deepest points, interior ones first, a subset diameter apart.
  std::vector<int> depth(grid.size(), -1);
  std::vector<int> frontier;
  for (int k : unit_points[unit]) {
    if (visited[k]) {
      depth[k] = 0;
      frontier.push_back(k);
    }
  }
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    const int k = frontier[head];
    const int i = grid.lattice_i[k], j = grid.lattice_j[k];
    const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
    for (int e = 0; e < 4; ++e) {
      const auto q = grid.point_at(ni[e], nj[e]);
      if (!q || unit_of[*q] != unit || depth[*q] >= 0) continue;
      depth[*q] = depth[k] + 1;
      frontier.push_back(*q);
    }
  }
  std::vector<int> order;
  for (int k : unit_points[unit]) {
    if (!visited[k]) order.push_back(k);
  }
  auto score = [&](int k) {
    const bool interior = ref.interior.at<unsigned char>(grid.y_px[k], grid.x_px[k]) != 0;
    return (interior ? 1e9 : 0.0) + (depth[k] < 0 ? 1e8 : depth[k]);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return score(a) > score(b); });
  std::vector<int> chosen;
  for (int k : order) {
    if (chosen.size() >= 6) break;
    bool far = true;
    for (int c : chosen) {
      if (std::hypot(grid.x_px[k] - grid.x_px[c], grid.y_px[k] - grid.y_px[c]) <
          2.0 * options.subset_radius_px) {
        far = false;
      }
    }
    if (far) chosen.push_back(k);
  }
  return chosen;
}

bool Correlator::Impl::seed_unit(const std::vector<int>& candidates, const BSplineImage& deformed,
                                 const cv::Mat& def32, const Field* previous,
                                 const ShapeParameters* hint, int hint_point, bool reseeding,
                                 detail::Workspace& ws, Field& field, int* tried, int* seed) const {
  const int half = options.subset_radius_px;
  for (int k : candidates) {
    const int x = grid.x_px[k], y = grid.y_px[k];
    // A candidate whose subset is too small would fail whatever the guess: skip the search.
    if (!detail::subset_large_enough(ref, x, y, options, ws)) continue;
    std::vector<ShapeParameters> guesses;
    int u0 = 0, v0 = 0;
    int radius = options.seed_search_radius_px;
    if (previous && previous->solution[k]) {
      guesses.push_back(previous->solution[k]->p);
      u0 = static_cast<int>(std::lround(previous->solution[k]->p.u));
      v0 = static_cast<int>(std::lround(previous->solution[k]->p.v));
    } else if (hint) {
      // Near the hint first (two subset radii), then the whole image. A reseed (a part of the
      // unit left unreached, e.g. across a crack) starts from the unit seed's displacement; a
      // unit seed from the region lead's displacement carried to (x, y) by its gradient.
      double hu = hint->u, hv = hint->v;
      if (!reseeding) {
        const double ddx = x - grid.x_px[hint_point], ddy = y - grid.y_px[hint_point];
        hu += hint->ux * ddx + hint->uy * ddy;
        hv += hint->vx * ddx + hint->vy * ddy;
      }
      u0 = static_cast<int>(std::lround(hu));
      v0 = static_cast<int>(std::lround(hv));
      if (radius == 0) radius = 2 * half;
    }
    // Reseeding (`hint`, no previous solution) with a candidate whose circle is cut by the ROI
    // or image boundary: near search only. The whole-image search of a truncated template is
    // the costliest (about 40 ms CPU at 924 x 768) and at an image border its match usually
    // lies outside the image, which the near window has already shown.
    const bool near_only = reseeding && hint && !(previous && previous->solution[k]) &&
                           ref.interior.at<unsigned char>(y, x) == 0;
    PointStatus last = PointStatus::not_converged;
    for (int attempt = 0; attempt < 3; ++attempt) {
      if (attempt == 1 || (attempt == 2 && radius > 0)) {
        // The warped subset left the image at the nearby optimum: the whole image would find
        // the same peak.
        if (attempt == 2 && (last == PointStatus::left_image || near_only)) break;
        const auto d = ncc_search(reference32, def32, x, y, half, u0, v0, attempt == 1 ? radius : 0,
                                  options.num_threads);
        if (!d) continue;
        ShapeParameters p;
        p.u = d->x;
        p.v = d->y;
        guesses.push_back(p);
      }
      if (guesses.empty()) continue;
      const ShapeParameters guess = guesses.back();
      guesses.clear();
      ++*tried;
      const detail::SubsetOutcome r =
          detail::solve_subset(ref, deformed, x, y, guess, false, 0.0, options, ws);
      last = r.status;
      if (r.status == PointStatus::valid) {
        field.status[k] = PointStatus::valid;
        field.solution[k] = r.solution;
        *seed = k;
        return true;
      }
      if (attempt == 1 && radius == 0) break;  // the whole image was searched already
    }
  }
  return false;
}

Correlator::Correlator(const cv::Mat& reference, const Roi& roi, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!options.validate(&error)) throw std::invalid_argument("DIC options: " + error);
  if (reference.empty() || reference.channels() != 1) {
    throw std::invalid_argument("DIC reference must be a non-empty grey image");
  }
  if (roi.mask.size() != reference.size()) {
    throw std::invalid_argument("DIC ROI mask and reference image differ in size");
  }
  impl_->options = options;
  impl_->roi = roi;
  impl_->grid = make_grid(roi, options.spacing_px);
  impl_->ref = detail::make_reference_data(reference, roi, options);
  reference.convertTo(impl_->reference32, CV_32F);
  impl_->make_units();
}

Correlator::~Correlator() = default;
const Grid& Correlator::grid() const { return impl_->grid; }
const Options& Correlator::options() const { return impl_->options; }
const Roi& Correlator::roi() const { return impl_->roi; }

namespace {
// True when the reference subset at a grid point is flat by IC-GN's own test (zero-mean norm at
// most 1e-9 per pixel, icgn.cc): such a point has no texture to correlate, whether or not a
// seed or a neighbour reached it.
bool flat_reference_subset(const detail::ReferenceData& ref, double x_px, double y_px) {
  const int x = static_cast<int>(std::lround(x_px)), y = static_cast<int>(std::lround(y_px));
  std::vector<double> values;
  for (std::size_t k = 0; k < ref.circle_dx.size(); ++k) {
    const int c = x + ref.circle_dx[k], r = y + ref.circle_dy[k];
    if (c >= 0 && r >= 0 && c < ref.width && r < ref.height)
      values.push_back(ref.f.at<double>(r, c));
  }
  const std::size_t count = values.size();
  if (count == 0) return false;
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(count);
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return !(std::sqrt(ss) > 1e-9 * static_cast<double>(count));
}

// A point is imprecise above this multiple of the frame's median sd (and the absolute bound).
constexpr double kImpreciseMedianFactor = 2.0;

// The frame's median of PointSolution::displacement_sd_px over its valid points (0 without).
double median_displacement_sd(const Field& field) {
  std::vector<double> sd;
  for (const auto& p : field.solution) {
    if (p) sd.push_back(p->displacement_sd_px);
  }
  if (sd.empty()) return 0.0;
  std::nth_element(sd.begin(), sd.begin() + sd.size() / 2, sd.end());
  return sd[sd.size() / 2];
}

// Marks `imprecise` the valid points whose displacement_sd_px exceeds `bound_px` (none when
// the bound is not positive).
void flag_imprecise_points(double bound_px, Field& field) {
  if (!(bound_px > 0.0)) return;
  for (std::size_t k = 0; k < field.solution.size(); ++k) {
    if (field.solution[k] && field.solution[k]->displacement_sd_px > bound_px) {
      field.status[k] = PointStatus::imprecise;
      field.solution[k].reset();
    }
  }
}
}  // namespace

FrameResult Correlator::correlate(const cv::Mat& deformed, const Field* previous) const {
  const auto start = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  if (deformed.size() != m.reference32.size() || deformed.channels() != 1) {
    throw std::invalid_argument("DIC: deformed image differs from the reference in size");
  }
  if (previous && previous->status.size() != m.grid.size()) previous = nullptr;
  const BSplineImage spline(deformed, m.options.interpolation, m.options.num_threads);
  cv::Mat def32;
  deformed.convertTo(def32, CV_32F);
  FrameResult result;
  Field& field = result.field;
  const std::size_t n = m.grid.size();
  field.status.assign(n, PointStatus::not_reached);
  field.solution.assign(n, std::nullopt);
  const int units = static_cast<int>(m.unit_points.size());
  std::vector<int> tried(units, 0), seeds(units, 0), first_seed(units, -1);
  std::vector<unsigned char> visited(n, 0);
  // Lead units first (one per region): their seeds come from a whole-image search (its stripes
  // shared among the threads); the other units of the region then search near the lead's seed.
  // The seeds do not depend on the thread count.
  std::vector<int> leads;
  for (int u = 0; u < units; ++u) {
    if (m.unit_lead[u] == u) leads.push_back(u);
  }
  std::vector<int> lead_seed(units, -1);
  for (std::size_t l = 0; l < leads.size(); ++l) {
    const int u = leads[l];
    detail::Workspace ws;
    int seed = -1;
    if (!m.seed_candidates[u].empty() &&
        m.seed_unit(m.seed_candidates[u], spline, def32, previous, nullptr, -1, false, ws, field,
                    &tried[u], &seed)) {
      visited[seed] = 2;
      lead_seed[u] = seed;
    }
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(m.options.num_threads)
  for (int t = 0; t < units; ++t) {
    const int u = m.unit_order[t];
    detail::Workspace ws;
    const bool lead = m.unit_lead[u] == u;
    // Seed, propagate; then reseed what stayed unreached (regions cut by a discontinuity).
    for (int round = 0; round < kMaxSeedRounds; ++round) {
      int seed = -1;
      if (round == 0 && lead) {
        seed = lead_seed[u];
        if (seed < 0) break;
      } else {
        const std::vector<int> candidates =
            round == 0 ? m.seed_candidates[u] : m.reseed_candidates(u, visited);
        const int lead_point = lead_seed[m.unit_lead[u]];
        const int hint_point = round == 0 ? lead_point : first_seed[u];
        if (candidates.empty() ||
            !m.seed_unit(candidates, spline, def32, previous,
                         hint_point >= 0 ? &field.solution[hint_point]->p : nullptr, hint_point,
                         round > 0, ws, field, &tried[u], &seed)) {
          break;
        }
      }
      ++seeds[u];
      if (seeds[u] == 1) first_seed[u] = seed;
      const double noise_level =
          detail::residual_level(m.ref, spline, m.grid.x_px[seed], m.grid.y_px[seed],
                                 field.solution[seed]->p, m.options, ws);
      using Entry = std::pair<double, int>;  // (zncc, point): best first
      std::priority_queue<Entry> queue;
      visited[seed] = 2;
      queue.emplace(field.solution[seed]->zncc, seed);
      while (!queue.empty()) {
        const int k = queue.top().second;
        queue.pop();
        const ShapeParameters& p = field.solution[k]->p;
        const int i = m.grid.lattice_i[k], j = m.grid.lattice_j[k];
        const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
        for (int e = 0; e < 4; ++e) {
          const auto q = m.grid.point_at(ni[e], nj[e]);
          if (!q || m.unit_of[*q] != u) continue;
          // A point found across a discontinuity may be tried once more from another side.
          const bool retry = visited[*q] == 1 && field.status[*q] == PointStatus::discontinuity;
          if (visited[*q] && !retry) continue;
          visited[*q] = static_cast<unsigned char>(visited[*q] + 1);
          const double dx = m.grid.x_px[*q] - m.grid.x_px[k];
          const double dy = m.grid.y_px[*q] - m.grid.y_px[k];
          ShapeParameters guess = p;
          guess.u += p.ux * dx + p.uy * dy;
          guess.v += p.vx * dx + p.vy * dy;
          const detail::SubsetOutcome r =
              detail::solve_subset(m.ref, spline, m.grid.x_px[*q], m.grid.y_px[*q], guess, true,
                                   noise_level, m.options, ws);
          field.status[*q] = r.status;
          if (r.status == PointStatus::valid) {
            visited[*q] = 2;
            field.solution[*q] = r.solution;
            queue.emplace(r.solution.zncc, *q);
          }
        }
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (field.status[k] == PointStatus::not_reached &&
        flat_reference_subset(m.ref, m.grid.x_px[k], m.grid.y_px[k])) {
      field.status[k] = PointStatus::no_texture;
    }
  }
  Summary& s = result.summary;
  // The precision check (Options::max_displacement_sd_px) runs after the discontinuity pass,
  // on its refits too, with the bound of the propagation's field.
  s.median_displacement_sd_px = median_displacement_sd(field);
  const double sd_bound = m.options.max_displacement_sd_px > 0.0
                              ? std::max(m.options.max_displacement_sd_px,
                                         kImpreciseMedianFactor * s.median_displacement_sd_px)
                              : 0.0;
  if (m.options.resolve_discontinuities) {
    detail::DiscontinuityPass pass =
        detail::resolve_discontinuities(m.ref, spline, m.grid, m.options, field);
    result.crack_sites = std::move(pass.sites);
    s.median_residual_grey = pass.median_residual_grey;
    s.points_split = pass.split;
    s.points_recovered = pass.recovered;
    s.points_invalidated = pass.invalidated;
  }
  flag_imprecise_points(sd_bound, field);
  s.points = static_cast<int>(n);
  s.units = units;
  long long iterations = 0;
  for (std::size_t k = 0; k < n; ++k) {
    ++s.status_counts[static_cast<int>(field.status[k])];
    if (field.solution[k]) iterations += field.solution[k]->iterations;
  }
  for (int u = 0; u < units; ++u) {
    s.seeds_tried += tried[u];
    s.seeds_accepted += seeds[u];
    s.units_seeded += seeds[u] > 0;
    if (first_seed[u] >= 0) result.seed_points.push_back(first_seed[u]);
  }
  const int valid = s.status_counts[static_cast<int>(PointStatus::valid)];
  s.mean_iterations = valid > 0 ? static_cast<double>(iterations) / valid : 0.0;
  s.termination = valid == 0                     ? Termination::no_valid_points
                  : valid == static_cast<int>(n) ? Termination::success
                                                 : Termination::partial;
  std::ostringstream msg;
  msg << valid << " of " << n << " points valid";
  for (int c = 1; c < kPointStatusCount; ++c) {
    if (s.status_counts[c] > 0) {
      msg << ", " << s.status_counts[c] << " " << status_name(static_cast<PointStatus>(c));
    }
  }
  if (s.points_split > 0 || s.points_recovered > 0 || s.points_invalidated > 0) {
    msg << " (discontinuity pass: " << s.points_split << " split at a crack, " << s.points_recovered
        << " recovered, " << s.points_invalidated << " invalidated)";
  }
  if (valid > 0) msg << "; median displacement sd " << s.median_displacement_sd_px << " px";
  msg << "; " << s.units_seeded << " of " << units << " propagation units seeded ("
      << s.seeds_accepted << " seeds, " << s.seeds_tried << " tried)";
  s.message = msg.str();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace kolsky::dic
