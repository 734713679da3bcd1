#pragma once
// Cracked speckle images with an exactly known answer (issue 22): a displacement jump across a
// straight line, full length or ending at a tip inside the frame, rendered from the analytic
// speckle (render_speckle: the pattern is evaluated at the exact material points, never
// interpolated, so the DIC's B-splines play no part in making the images). The scorer sorts the
// DIC points by their centre's distance to the crack and counts the silently wrong ones.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dic_test_util.h"
#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"

namespace kolsky::dic::testing {

// A crack along the line through (x0, y0) at angle_rad from +x (image axes). The material on
// the side of the line's left normal n = (-sin, cos) moves by `jump` = opening * n + sliding * t
// (t = (cos, sin)) in addition to the background (a translation plus a homogeneous strain).
// With `has_tip` the crack runs from -infinity up to `tip_along_px` along t (measured from
// (x0, y0)) and its jump falls smoothly to zero at the tip over `taper_px`; beyond the tip the
// material is continuous.
struct CrackCase {
  std::string name;
  double x0_px = 128.0, y0_px = 128.0, angle_rad = 0.0;
  double opening_px = 0.0, sliding_px = 0.0;
  bool has_tip = false;
  double tip_along_px = 0.0, taper_px = 100.0;
  double background_u_px = 0.3, background_v_px = 0.2, background_strain = 0.0;
  double noise = 0.01;  // fraction of full scale
  int size_px = 256;
  int bit_depth = 8;
  std::uint64_t speckle_seed = 7;
  // The speckle: test_speckle()'s (about 3 px spots, dense) unless changed.
  double spot_sigma_px = 0.9, spots_per_px2 = 0.15;

  double nx() const { return -std::sin(angle_rad); }
  double ny() const { return std::cos(angle_rad); }
  double tx() const { return std::cos(angle_rad); }
  double ty() const { return std::sin(angle_rad); }
  double along(double x, double y) const { return (x - x0_px) * tx() + (y - y0_px) * ty(); }
  double across(double x, double y) const { return (x - x0_px) * nx() + (y - y0_px) * ny(); }
  // Fraction of the full jump at `along`: a smoothstep from 1 at taper_px behind the tip to 0
  // at the tip (C1, so that the continuous material beside the tip carries no kink a
  // first-order subset could not follow).
  double jump_factor(double s) const {
    if (!has_tip) return 1.0;
    const double t = std::clamp((tip_along_px - s) / taper_px, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
  }
  // Distance from (x, y) to the crack (the line, or the ray behind the tip).
  double distance_px(double x, double y) const {
    const double s = along(x, y), d = std::abs(across(x, y));
    if (!has_tip || s <= tip_along_px) return d;
    return std::hypot(s - tip_along_px, d);
  }
  Displacement truth(double x, double y) const {
    const double cx = 0.5 * size_px;
    Displacement b{background_u_px + background_strain * (x - cx),
                   background_v_px - 0.3 * background_strain * (y - cx)};
    if (across(x, y) > 0.0) {
      const double f = jump_factor(along(x, y));
      b.u += f * (opening_px * nx() + sliding_px * tx());
      b.v += f * (opening_px * ny() + sliding_px * ty());
    }
    return b;
  }
  // Local jump magnitude at the foot of (x, y) on the crack.
  double local_jump_px(double x, double y) const {
    return jump_factor(along(x, y)) * std::hypot(opening_px, sliding_px);
  }
};

// A full-length crack through (131.3, 126.6): off the grid lines and off the image centre, so
// the line passes between grid points at varying distances.
inline CrackCase crack_through_frame(const std::string& name, double angle_deg, double opening_px,
                                     double sliding_px) {
  CrackCase c;
  c.name = name;
  c.angle_rad = angle_deg * 3.14159265358979323846 / 180.0;
  c.opening_px = opening_px;
  c.sliding_px = sliding_px;
  c.x0_px = 131.3;
  c.y0_px = 126.6;
  return c;
}

struct CrackImages {
  cv::Mat reference, deformed;
};

inline CrackImages render_crack_case(const CrackCase& c) {
  SpeckleOptions speckle = test_speckle(c.size_px, c.speckle_seed);
  speckle.spot_sigma_px = c.spot_sigma_px;
  speckle.spots_per_px2 = c.spots_per_px2;
  const SpecklePattern pattern(speckle);
  RenderOptions r;
  r.width_px = r.height_px = c.size_px;
  r.supersampling = 3;
  r.noise_std = c.noise;
  r.bit_depth = c.bit_depth;
  r.noise_seed = 11;
  CrackImages out;
  out.reference = render_speckle(pattern, r, {}, 2);
  r.noise_seed = 12;
  const CrackCase copy = c;
  out.deformed = render_speckle(
      pattern, r, [copy](double x, double y) { return copy.truth(x, y); }, 2);
  return out;
}

struct CrackScore {
  int silent_wrong = 0;  // valid and more than kSilentErrorPx from its own side's truth
  double worst_error_px = 0.0;
  int near_points = 0;     // centre within [kRecoverFromPx, R + 3] of the crack, jump >= 0.5
  int near_recovered = 0;  // of those, valid and correct
  int far_points = 0;      // centre farther than R + 3 from the crack
  int far_lost = 0;        // of those, not valid or not correct
  int flagged_discontinuity = 0;
  double recovered_fraction() const {
    return near_points > 0 ? static_cast<double>(near_recovered) / near_points : 1.0;
  }
};

inline constexpr double kSilentErrorPx = 0.1;  // issue 22, point 1
inline constexpr double kRecoverFromPx = 3.0;  // issue 22, point 2
inline constexpr double kFarMarginPx = 3.0;    // "R + 3 px"
inline constexpr double kMinJumpForRecoveryPx = 0.5;

inline CrackScore score_crack_case(const CrackCase& c, const Grid& grid, const Field& field,
                                   int radius_px, bool verbose = false) {
  CrackScore s;
  for (std::size_t k = 0; k < field.status.size(); ++k) {
    const double x = grid.x_px[k], y = grid.y_px[k];
    const double distance = c.distance_px(x, y);
    s.flagged_discontinuity += field.status[k] == PointStatus::discontinuity;
    const auto& p = field.solution[k];
    double error = 0.0;
    if (p) {
      const Displacement t = c.truth(x, y);
      error = std::hypot(p->p.u - t.u, p->p.v - t.v);
      if (distance < 0.5) {  // on the line: either side's answer is its own
        CrackCase flipped = c;
        flipped.opening_px = flipped.sliding_px = 0.0;
        const Displacement t0 = flipped.truth(x, y);
        const double jx = c.opening_px * c.nx() + c.sliding_px * c.tx();
        const double jy = c.opening_px * c.ny() + c.sliding_px * c.ty();
        const double f = c.jump_factor(c.along(x, y));
        error = std::min(std::hypot(p->p.u - t0.u, p->p.v - t0.v),
                         std::hypot(p->p.u - t0.u - f * jx, p->p.v - t0.v - f * jy));
      }
      if (error > kSilentErrorPx) {
        ++s.silent_wrong;
        if (verbose) {
          std::printf("  wrong: (%g, %g) distance %.1f error %.3f zncc %.4f pixels %d sd %.3f%s\n",
                      x, y, distance, error, p->zncc, p->pixels, p->displacement_sd_px,
                      p->truncated_at_discontinuity ? " (split)" : "");
        }
      }
      s.worst_error_px = std::max(s.worst_error_px, error);
    }
    const bool correct = p && error <= kSilentErrorPx;
    // Subsets that could leave the deformed image are not scored.
    const double edge = radius_px + 4.0;
    const bool interior =
        x >= edge && y >= edge && x <= c.size_px - 1 - edge && y <= c.size_px - 1 - edge;
    if (!interior) continue;
    if (distance > radius_px + kFarMarginPx) {
      ++s.far_points;
      s.far_lost += !correct;
      if (verbose && !correct) {
        std::printf("  far lost: (%g, %g) %s\n", x, y, status_name(field.status[k]));
      }
    } else if (distance >= kRecoverFromPx && c.local_jump_px(x, y) >= kMinJumpForRecoveryPx) {
      ++s.near_points;
      s.near_recovered += correct;
    }
  }
  return s;
}

inline Options crack_case_options(Interpolation interpolation = Interpolation::biquintic) {
  Options o;
  o.subset_radius_px = 15;
  o.spacing_px = 6;
  o.interpolation = interpolation;
  o.num_threads = 2;
  return o;
}

}  // namespace kolsky::dic::testing
