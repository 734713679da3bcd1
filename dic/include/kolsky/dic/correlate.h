#pragma once
// One reference, one deformed image: the Ncorr method (Blaber, Adair and Antoniou 2015).
// Subsets are circles of radius R around grid points, truncated to the ROI pixels connected
// to the centre; inverse-compositional Gauss-Newton (IC-GN) with the first-order shape function
// on the ZNSSD criterion; reliability-guided propagation from seeds, ordered by correlation
// quality. Coordinates in pixels (x right, y down) of the reference image.
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/dic/bspline.h"
#include "kolsky/dic/roi.h"

namespace kolsky::dic {

struct Options {
  // Ncorr's defaults for a 924 x 768 frame (ncorr_defaults(924, 768), docs/dic.md): subset
  // radius 24 px, grid step 3 px; biquintic.
  int subset_radius_px = 24;
  int spacing_px = 3;
  Interpolation interpolation = Interpolation::biquintic;
  // IC-GN stops when the update moves the subset edge by less than this (|du|, |dv| and
  // R * |d grad u|, Euclidean), or fails after max_iterations.
  double convergence_tolerance_px = 1e-3;
  int max_iterations = 50;
  // A point is valid only if ZNCC >= min_correlation (ZNSSD = 2 (1 - ZNCC) <= 2 (1 - min)).
  double min_correlation = 0.9;
  // Truncated subsets (ROI boundary or discontinuity) keep at least this fraction of the
  // pixels of the full circle, or the point is invalid.
  double min_subset_fraction = 0.4;
  // Discontinuity truncation: every converged subset is checked for a coherent patch of large
  // residuals (a crack); the patch is cut off and IC-GN rerun on the part with the centre.
  bool truncate_discontinuities = true;
  // Discontinuity pass after propagation (docs/dic.md, "Cracks"): a point whose residual
  // (PointSolution::residual_grey squared) exceeds straddle_residual_ratio times the frame's
  // median, or that failed, is compared with its clean neighbours within 2 R + spacing; where
  // their displacements carried to it split into two sides, the subset is split along the line
  // that best separates the two sides' residuals, refitted on its centre's side (keeping
  // `discontinuity_margin_px` from the line, 0: the interpolation stencil, 2 px bicubic and
  // 3 px biquintic) and verified, or marked `discontinuity`.
  bool resolve_discontinuities = true;
  double straddle_residual_ratio = 2.0;
  double discontinuity_margin_px = 0.0;
  // A converged point is `imprecise` when its predicted displacement standard deviation
  // (PointSolution::displacement_sd_px) exceeds both this and twice the frame's median: a
  // subset much less precise than the rest of the field (cut short at the image edge or at a
  // crack, or over a patch of sparse speckle), whose noise alone could move it by the 0.1 px
  // of a silent error (4 standard deviations). A uniformly noisy frame keeps its points (the
  // frame's median is in the Summary). 0 turns the check off.
  double max_displacement_sd_px = 0.025;
  // Seeds: integer guess by normalised cross-correlation within this radius of the expected
  // position (0: the whole image), then IC-GN.
  int seed_search_radius_px = 0;
  std::vector<cv::Point> seeds_px;  // given seeds (reference pixels); empty: automatic
  // Threads sharing the propagation units (up to 4 bands per region, fixed independently of
  // this number, so the results do not depend on it).
  int num_threads = 1;

  bool validate(std::string* error) const;
};

// Ncorr's initial DIC parameters for an image of the given size (ncorr_gui_setdicparams.m of
// Ncorr v1.2, Blaber et al. 2015): subset radius round((w + h) / 2 / 35) clamped to [10, 200],
// and Ncorr's "spacing" (pixels skipped between points) round((w + h - 400) / 2 / 400) clamped
// to [0, 20], i.e. a grid step of spacing + 1 px. For 924 x 768: radius 24, step 3 px, which
// are the Options defaults.
struct NcorrDefaults {
  int subset_radius_px = 24;
  int spacing_px = 3;  // Kolsky's grid step (Ncorr's spacing + 1)
};
NcorrDefaults ncorr_defaults(int width_px, int height_px);

// Why a point has, or has not, a result. Only `valid` points carry numbers.
enum class PointStatus {
  valid,
  not_reached,      // propagation never reached it (isolated, or all neighbours failed)
  not_converged,    // IC-GN hit the iteration cap or diverged
  low_correlation,  // converged, ZNCC below min_correlation
  left_image,       // the warped subset left the deformed image
  too_few_pixels,   // truncated subset smaller than min_subset_fraction
  no_texture,       // Gauss-Newton Hessian singular (flat subset)
  discontinuity,    // the centre lies on the far side of, or on, a detected discontinuity
  imprecise,        // converged, but the noise leaves its displacement too uncertain
};
const char* status_name(PointStatus status);
inline constexpr int kPointStatusCount = 9;

// First-order shape function parameters: displacement (u, v) of the subset centre and its
// gradient with respect to reference coordinates.
struct ShapeParameters {
  double u = 0.0, ux = 0.0, uy = 0.0;
  double v = 0.0, vx = 0.0, vy = 0.0;
};

struct PointSolution {
  ShapeParameters p;
  double zncc = 0.0;
  // RMS of the fit's residual per pixel in grey levels of the reference,
  // sqrt(ZNSSD * sum (f - fm)^2 / n): about sqrt(2) times the image noise where the subset
  // follows the shape function, more where it straddles a discontinuity.
  double residual_grey = 0.0;
  // The standard deviation of the displacement the image noise leaves, the larger over u and v
  // of the Gauss-Newton covariance residual_grey^2 H^-1 (H the subset's Hessian: Pan et al.
  // 2008's SSSIG criterion generalised to the first-order shape function). Small subsets, a
  // sparse or coarse speckle and a cut at a crack raise it.
  double displacement_sd_px = 0.0;
  int iterations = 0;
  int pixels = 0;  // pixels in the (possibly truncated) subset
  bool truncated_at_roi = false;
  bool truncated_at_discontinuity = false;
};

// Grid points: every spacing-th pixel inside the ROI, (x, y) = (i * spacing, j * spacing).
struct Grid {
  int spacing_px = 1;
  int nx = 0, ny = 0;     // lattice size
  std::vector<int> x_px;  // per point
  std::vector<int> y_px;
  std::vector<int> region;  // ROI region label (1-based)
  std::vector<int> lattice_i, lattice_j;
  std::vector<int> lattice_index;  // nx * ny entries: point index, or -1 where not in the ROI
  std::size_t size() const { return x_px.size(); }
  std::optional<int> point_at(int i, int j) const;
};
Grid make_grid(const Roi& roi, int spacing_px);

struct Field {
  std::vector<PointStatus> status;
  std::vector<std::optional<PointSolution>> solution;  // engaged exactly when status == valid
  std::size_t valid_count() const;
};

enum class Termination { success, partial, no_valid_points };
const char* termination_name(Termination termination);

struct Summary {
  Termination termination = Termination::no_valid_points;
  std::string message;
  int points = 0;
  int status_counts[kPointStatusCount] = {};
  int seeds_tried = 0;     // IC-GN runs from seed guesses
  int seeds_accepted = 0;  // including reseeds of parts left unreached
  int units = 0;           // propagation units (regions x threads bands)
  int units_seeded = 0;    // units where at least one seed converged
  double mean_iterations = 0.0;
  // The frame's median of PointSolution::residual_grey over the first pass's valid points
  // (grey levels): the noise level the discontinuity pass compares against.
  double median_residual_grey = 0.0;
  // The frame's median of PointSolution::displacement_sd_px over the valid points before the
  // precision check (px).
  double median_displacement_sd_px = 0.0;
  int points_split = 0;        // valid after a split at a crack
  int points_recovered = 0;    // failed in propagation, valid after the discontinuity pass
  int points_invalidated = 0;  // valid in propagation, `discontinuity` after the pass
  double seconds = 0.0;
};

// A crack crossing a subset, found by the discontinuity pass: the line that separates the two
// sides' residuals and the jump between the two sides' fields at the line.
struct CrackSite {
  int point = -1;                       // grid index of the subset
  double x_px = 0, y_px = 0;            // the subset centre's foot on the line (reference image)
  double normal_x = 0, normal_y = 0;    // unit normal of the line, from the centre's side out
  double jump_u_px = 0, jump_v_px = 0;  // far side minus the centre's side, at the foot
  bool centre_on_line = false;          // the centre lies within 1 px of the line (point invalid)
};

struct FrameResult {
  Field field;
  Summary summary;
  std::vector<CrackSite> crack_sites;  // one per subset split or invalidated at a crack
  std::vector<int> seed_points;        // grid index of the first accepted seed of each seeded unit
};

// Reference image, ROI and grid with what IC-GN precomputes (gradients, subset masks).
class Correlator {
 public:
  // Throws std::invalid_argument when options.validate() fails or sizes differ.
  Correlator(const cv::Mat& reference, const Roi& roi, const Options& options);
  ~Correlator();
  Correlator(const Correlator&) = delete;
  Correlator& operator=(const Correlator&) = delete;

  const Grid& grid() const;
  const Options& options() const;
  const Roi& roi() const;
  // Correlates `deformed` (same size). `previous`, when given, is the result of the previous
  // frame against this same reference: seeds start from it (seeds carried frame to frame).
  FrameResult correlate(const cv::Mat& deformed, const Field* previous = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kolsky::dic
