#pragma once
// A frame sequence against a first reference, with reference updating (Ncorr's step
// analysis): when the current reference decorrelates (a seed fails, or the valid fraction
// drops), the previous frame becomes the reference, with an ROI carried forward by the
// measured displacements, and displacements are composed back to the first reference:
// U_m(P) = U_k(P) + u_{k->m}(P + U_k(P)), u_{k->m} taken from the nearest valid grid point of
// reference k with its first-order shape function.
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "kolsky/dic/correlate.h"
#include "kolsky/dic/cracks.h"
#include "kolsky/dic/speckle.h"
#include "kolsky/dic/strain.h"

namespace kolsky::dic {

struct SequenceOptions {
  Options correlation;
  StrainOptions strain;
  CrackOptions cracks;
  // Update the reference when the valid fraction falls below this times the valid fraction of
  // the first frame correlated against the current reference, or when any seed fails.
  double update_below_valid_ratio = 0.9;
  bool reference_updating = true;
  bool validate(std::string* error) const;
};

struct TrackedPoint {
  double u = 0.0, v = 0.0;  // px, relative to the first reference, at the original grid point
  double zncc = 0.0;        // against the current reference
  // The predicted standard deviation of (u, v) from the image noise
  // (PointSolution::displacement_sd_px), added in quadrature over the references composed.
  double displacement_sd_px = 0.0;
};

struct FrameOutput {
  int frame = 0;            // 1-based count of frames added (the reference is frame 0)
  int reference_frame = 0;  // frame the displacements were correlated against
  bool reference_updated = false;
  std::vector<PointStatus> status;  // on the original grid
  std::vector<std::optional<TrackedPoint>> point;
  StrainField strains;
  // The discontinuity pass's sites, carried to the first reference, and the cracks measured
  // from them on this frame's field (cracks.h).
  std::vector<CrackSite> crack_sites;
  std::vector<CrackPath> cracks;
  Summary summary;  // of the correlation against the current reference
  std::size_t valid_count() const;
};

class SequenceAnalysis {
 public:
  // Throws std::invalid_argument on invalid options or sizes.
  SequenceAnalysis(const cv::Mat& reference, const Roi& roi, const SequenceOptions& options);
  ~SequenceAnalysis();
  SequenceAnalysis(const SequenceAnalysis&) = delete;
  SequenceAnalysis& operator=(const SequenceAnalysis&) = delete;

  const Grid& grid() const;  // the original grid in the first reference
  const SequenceOptions& options() const;
  // Correlates the next frame (same size as the reference).
  FrameOutput add(const cv::Mat& frame);
  int reference_updates() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kolsky::dic
