#pragma once
// IC-GN on one subset (internal). Reference data precomputed once per reference image.
#include <opencv2/core.hpp>
#include <vector>

#include "kolsky/dic/bspline.h"
#include "kolsky/dic/correlate.h"

namespace kolsky::dic::detail {

struct ReferenceData {
  int width = 0, height = 0;
  cv::Mat f, fx, fy;  // CV_64F reference values and B-spline gradients at pixel centres
  cv::Mat labels;     // CV_32S ROI labels (0 outside)
  cv::Mat interior;   // CV_8U: 1 where the whole circle of radius R lies in one region
  std::vector<int> circle_dx, circle_dy;  // offsets of the full circle
};

ReferenceData make_reference_data(const cv::Mat& reference, const Roi& roi, const Options& o);

// Per-thread scratch space.
struct Workspace {
  std::vector<int> dx, dy;
  std::vector<double> ddx, ddy;
  std::vector<double> f, sd, g, residual;
  std::vector<int> flood;
  std::vector<double> map, smooth;
  std::vector<int> map_count;
};

struct SubsetOutcome {
  PointStatus status = PointStatus::not_converged;
  PointSolution solution;  // meaningful when status == valid
};

// `guess_converged`: the guess is a converged neighbour's solution (not an integer NCC guess),
// so the discontinuity check may segment the residuals at it. `noise_level`: the median local
// mean of N r^2 of a reliable subset of this frame (residual_level of a seed); 0 = unknown.
SubsetOutcome solve_subset(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                           const ShapeParameters& guess, bool guess_converged, double noise_level,
                           const Options& o, Workspace& ws);
// True when the (truncated) subset at (xc, yc) keeps enough pixels to be solved
// (min_subset_fraction of the full circle, and at least 6).
bool subset_large_enough(const ReferenceData& ref, int xc, int yc, const Options& o, Workspace& ws);
// The subset of (xc, yc) (the circle truncated at the ROI, connected to the centre) into
// ws.dx, ws.dy.
void subset_pixels(const ReferenceData& ref, int xc, int yc, const Options& o, Workspace& ws);
// IC-GN on the pixels ws.dx, ws.dy (offsets from (xc, yc), set by the caller; the centre need
// not be among them), from `guess`. `solution` is filled for any converged fit; `status` is
// valid, low_correlation (ZNCC below the option) or the failure.
SubsetOutcome solve_pixels(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                           const ShapeParameters& guess, const Options& o, Workspace& ws);
double residual_level(const ReferenceData& ref, const BSplineImage& deformed, int xc, int yc,
                      const ShapeParameters& p, const Options& o, Workspace& ws);

}  // namespace kolsky::dic::detail
