#include "kolsky/dic/sequence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <tuple>

namespace kolsky::dic {

bool SequenceOptions::validate(std::string* error) const {
  if (!correlation.validate(error) || !strain.validate(error) || !cracks.validate(error)) {
    return false;
  }
  if (!(update_below_valid_ratio >= 0.0 && update_below_valid_ratio <= 1.0)) {
    if (error) *error = "update_below_valid_ratio must lie in [0, 1]";
    return false;
  }
  return true;
}

std::size_t FrameOutput::valid_count() const {
  std::size_t n = 0;
  for (const auto& p : point) n += p.has_value();
  return n;
}

struct SequenceAnalysis::Impl {
  SequenceOptions options;
  Roi first_roi;
  Grid grid;  // original
  std::unique_ptr<Correlator> correlator;
  int reference_frame = 0;
  int frames = 0;
  int updates = 0;
  // Total displacement of each original point at the current reference (nullopt: lost).
  std::vector<std::optional<Displacement>> base;
  std::vector<double> base_sd_px;  // its predicted sd (TrackedPoint::displacement_sd_px)
  double baseline_valid_fraction = -1.0;
  cv::Mat previous_frame;
  std::optional<Field> previous_field;  // against the current reference
  std::optional<FrameOutput> previous_output;

  // The crack sites of the current reference in square cells of side `cell`, to find those
  // near a point.
  struct SiteIndex {
    const std::vector<CrackSite>* sites = nullptr;
    double cell = 1.0;
    int nx = 0, ny = 0;
    std::vector<std::vector<int>> bucket;
    SiteIndex(const std::vector<CrackSite>& s, double cell_px, int width, int height)
        : sites(&s), cell(cell_px) {
      nx = static_cast<int>(width / cell) + 1;
      ny = static_cast<int>(height / cell) + 1;
      bucket.resize(static_cast<std::size_t>(nx) * ny);
      for (std::size_t k = 0; k < s.size(); ++k) {
        const int i = std::clamp(static_cast<int>(s[k].x_px / cell), 0, nx - 1);
        const int j = std::clamp(static_cast<int>(s[k].y_px / cell), 0, ny - 1);
        bucket[static_cast<std::size_t>(j) * nx + i].push_back(static_cast<int>(k));
      }
    }
    // True when the segment from (x, y) to (qx, qy) crosses the line of a site within `reach`
    // of both ends along the line (reach <= cell).
    bool crosses(double x, double y, double qx, double qy, double reach) const {
      const int i0 = static_cast<int>(x / cell), j0 = static_cast<int>(y / cell);
      for (int j = std::max(0, j0 - 1); j <= std::min(ny - 1, j0 + 1); ++j) {
        for (int i = std::max(0, i0 - 1); i <= std::min(nx - 1, i0 + 1); ++i) {
          for (int k : bucket[static_cast<std::size_t>(j) * nx + i]) {
            const CrackSite& c = (*sites)[k];
            const double sp = c.normal_x * (x - c.x_px) + c.normal_y * (y - c.y_px);
            const double sq = c.normal_x * (qx - c.x_px) + c.normal_y * (qy - c.y_px);
            if ((sp > 0.0) == (sq > 0.0)) continue;
            const double tx = -c.normal_y, ty = c.normal_x;
            const double ap = tx * (x - c.x_px) + ty * (y - c.y_px);
            const double aq = tx * (qx - c.x_px) + ty * (qy - c.y_px);
            if (std::abs(ap) <= reach && std::abs(aq) <= reach) return true;
          }
        }
      }
      return false;
    }
  };

  // Displacement from the current reference's field at position (x, y) of that reference: the
  // nearest of the four surrounding valid grid points, carried by its shape function, never
  // one across a crack the current reference's discontinuity pass found.
  // The displacement at (x, y), the ZNCC and the predicted sd of the nearest valid point.
  struct Sample {
    Displacement d;
    double zncc = 0.0, sd_px = 0.0;
  };
  std::optional<Sample> sample(const Field& f, const SiteIndex& sites, double x, double y) const {
    const Grid& g = correlator->grid();
    const double s = g.spacing_px;
    const double reach = std::min(sites.cell, 0.5 * options.correlation.subset_radius_px + s);
    const int i0 = static_cast<int>(std::floor(x / s)), j0 = static_cast<int>(std::floor(y / s));
    double best = 1e300;
    std::optional<Sample> out;
    for (int j = j0; j <= j0 + 1; ++j) {
      for (int i = i0; i <= i0 + 1; ++i) {
        const auto q = g.point_at(i, j);
        if (!q || !f.solution[*q]) continue;
        const double dx = x - g.x_px[*q], dy = y - g.y_px[*q];
        const double d2 = dx * dx + dy * dy;
        if (d2 >= best) continue;
        if (sites.crosses(x, y, g.x_px[*q], g.y_px[*q], reach)) continue;
        best = d2;
        const ShapeParameters& p = f.solution[*q]->p;
        out = Sample{Displacement{p.u + p.ux * dx + p.uy * dy, p.v + p.vx * dx + p.vy * dy},
                     f.solution[*q]->zncc, f.solution[*q]->displacement_sd_px};
      }
    }
    return out;
  }

  FrameOutput compose(const FrameResult& r) const {
    FrameOutput out;
    const std::size_t n = grid.size();
    out.status.assign(n, PointStatus::not_reached);
    out.point.assign(n, std::nullopt);
    const bool identity = reference_frame == 0;
    const SiteIndex sites(r.crack_sites,
                          0.5 * options.correlation.subset_radius_px + grid.spacing_px,
                          first_roi.mask.cols, first_roi.mask.rows);
    for (std::size_t k = 0; k < n; ++k) {
      if (identity) {
        out.status[k] = r.field.status[k];
        if (r.field.solution[k]) {
          const auto& s = *r.field.solution[k];
          out.point[k] = TrackedPoint{s.p.u, s.p.v, s.zncc, s.displacement_sd_px};
        }
        continue;
      }
      if (!base[k]) continue;
      const double x = grid.x_px[k] + base[k]->u, y = grid.y_px[k] + base[k]->v;
      const auto d = sample(r.field, sites, x, y);
      if (!d) continue;
      out.status[k] = PointStatus::valid;
      out.point[k] = TrackedPoint{base[k]->u + d->d.u, base[k]->v + d->d.v, d->zncc,
                                  std::hypot(base_sd_px[k], d->sd_px)};
    }
    return out;
  }

  // A position (x, y) of the current reference carried back to the first reference: x - U(X)
  // with U the total displacement of the original grid point X whose current position lies
  // nearest (two fixed-point rounds).
  std::pair<double, double> to_first_reference(double x, double y) const {
    if (reference_frame == 0) return {x, y};
    double X = x, Y = y;
    for (int round = 0; round < 2; ++round) {
      const int i0 = static_cast<int>(std::lround(X / grid.spacing_px));
      const int j0 = static_cast<int>(std::lround(Y / grid.spacing_px));
      double best = 1e300;
      std::optional<Displacement> u;
      for (int j = j0 - 2; j <= j0 + 2; ++j) {
        for (int i = i0 - 2; i <= i0 + 2; ++i) {
          const auto q = grid.point_at(i, j);
          if (!q || !base[*q]) continue;
          const double d2 = std::pow(grid.x_px[*q] + base[*q]->u - x, 2) +
                            std::pow(grid.y_px[*q] + base[*q]->v - y, 2);
          if (d2 < best) {
            best = d2;
            u = base[*q];
          }
        }
      }
      if (!u) break;
      X = x - u->u;
      Y = y - u->v;
    }
    return {X, Y};
  }

  // ROI of the new reference: the first ROI carried by the displacements of the last output.
  Roi carried_roi(const FrameOutput& last) const {
    const cv::Mat& mask = first_roi.mask;
    cv::Mat carried(mask.size(), CV_8U, cv::Scalar(0));
    const double s = grid.spacing_px;
    for (int r = 0; r < mask.rows; ++r) {
      for (int c = 0; c < mask.cols; ++c) {
        if (!mask.at<unsigned char>(r, c)) continue;
        const int i0 = static_cast<int>(std::lround(c / s)),
                  j0 = static_cast<int>(std::lround(r / s));
        std::optional<TrackedPoint> t;
        double best = 1e300;
        for (int j = j0 - 1; j <= j0 + 1; ++j) {
          for (int i = i0 - 1; i <= i0 + 1; ++i) {
            const auto q = grid.point_at(i, j);
            if (!q || !last.point[*q]) continue;
            const double d2 = std::pow(grid.x_px[*q] - c, 2) + std::pow(grid.y_px[*q] - r, 2);
            if (d2 < best) {
              best = d2;
              t = last.point[*q];
            }
          }
        }
        if (!t) continue;
        const int x = static_cast<int>(std::lround(c + t->u));
        const int y = static_cast<int>(std::lround(r + t->v));
        if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows)
          carried.at<unsigned char>(y, x) = 255;
      }
    }
    cv::morphologyEx(carried, carried, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    return make_roi(carried);
  }
};

SequenceAnalysis::SequenceAnalysis(const cv::Mat& reference, const Roi& roi,
                                   const SequenceOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!options.validate(&error)) throw std::invalid_argument("DIC options: " + error);
  impl_->options = options;
  impl_->first_roi = roi;
  impl_->correlator = std::make_unique<Correlator>(reference, roi, options.correlation);
  impl_->grid = impl_->correlator->grid();
  impl_->base.assign(impl_->grid.size(), Displacement{});
  impl_->base_sd_px.assign(impl_->grid.size(), 0.0);
}

SequenceAnalysis::~SequenceAnalysis() = default;
const Grid& SequenceAnalysis::grid() const { return impl_->grid; }
const SequenceOptions& SequenceAnalysis::options() const { return impl_->options; }
int SequenceAnalysis::reference_updates() const { return impl_->updates; }

FrameOutput SequenceAnalysis::add(const cv::Mat& frame) {
  Impl& m = *impl_;
  ++m.frames;
  FrameResult r = m.correlator->correlate(frame, m.previous_field ? &*m.previous_field : nullptr);
  const double fraction = r.field.status.empty()
                              ? 0.0
                              : static_cast<double>(r.field.valid_count()) / r.field.status.size();
  const bool seeds_failed = r.summary.units_seeded < r.summary.units;
  const bool degraded = m.baseline_valid_fraction >= 0.0 &&
                        fraction < m.options.update_below_valid_ratio * m.baseline_valid_fraction;
  bool updated = false;
  if (m.options.reference_updating && (seeds_failed || degraded) && m.previous_output &&
      m.previous_output->frame != m.reference_frame) {
    // Step analysis: the previous frame becomes the reference.
    const FrameOutput& last = *m.previous_output;
    for (std::size_t k = 0; k < m.grid.size(); ++k) {
      m.base[k] =
          last.point[k]
              ? std::optional<Displacement>(Displacement{last.point[k]->u, last.point[k]->v})
              : std::nullopt;
      m.base_sd_px[k] = last.point[k] ? last.point[k]->displacement_sd_px : 0.0;
    }
    const Roi roi = m.carried_roi(last);
    m.correlator = std::make_unique<Correlator>(m.previous_frame, roi, m.options.correlation);
    m.reference_frame = last.frame;
    ++m.updates;
    updated = true;
    r = m.correlator->correlate(frame, nullptr);
    m.baseline_valid_fraction = -1.0;
  }
  if (m.baseline_valid_fraction < 0.0) {
    m.baseline_valid_fraction =
        r.field.status.empty() ? 0.0
                               : static_cast<double>(r.field.valid_count()) / r.field.status.size();
  }
  FrameOutput out = m.compose(r);
  out.frame = m.frames;
  out.reference_frame = m.reference_frame;
  out.reference_updated = updated;
  out.summary = r.summary;
  std::vector<std::optional<Displacement>> d(m.grid.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (out.point[k]) d[k] = Displacement{out.point[k]->u, out.point[k]->v};
  }
  out.strains = compute_strains(m.grid, d, m.options.strain);
  out.crack_sites = r.crack_sites;
  for (CrackSite& site : out.crack_sites) {
    std::tie(site.x_px, site.y_px) = m.to_first_reference(site.x_px, site.y_px);
    site.point = -1;  // a point of the current reference's grid, not of the original one
  }
  out.cracks = measure_cracks(m.grid, d, out.crack_sites, m.options.correlation.subset_radius_px,
                              m.options.cracks);
  m.previous_frame = frame.clone();
  m.previous_field = std::move(r.field);
  m.previous_output = out;
  return out;
}

}  // namespace kolsky::dic
