#pragma once
// Camera frames of a simulated specimen: the analytic speckle pattern of kolsky::dic painted on
// the reference configuration and carried by every block of the deformed mesh, so that cracks
// open as real discontinuities and flaws (no blocks) stay dark. Each pixel integrates the
// pattern over n x n sub-samples: a sub-sample at image point x lies in a deformed triangle,
// whose barycentric coordinates give the material point X (linear blocks map exactly), and
// contributes I(X). No reference image is interpolated.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "kolsky/dic/speckle.h"

namespace kolsky::pipelines {

struct BodyImageOptions {
  int width_px = 924;
  int height_px = 768;
  int supersampling = 3;        // 1 to 8
  double gap_intensity = 0.02;  // fraction of full scale where no material is seen
  double noise_std = 0.0;       // Gaussian, fraction of full scale
  int bit_depth = 10;           // values 0 .. 2^bit_depth - 1 in a 16-bit container
  std::uint64_t noise_seed = 1;
  int num_threads = 1;
};

// Triangles with their own corner positions (blocks own their nodes), in image pixels:
// reference (material) and current (deformed) corners, three per triangle.
struct BlockCorners {
  std::vector<std::array<double, 6>> reference_px;  // x0 y0 x1 y1 x2 y2
  std::vector<std::array<double, 6>> current_px;
};

// CV_16U image of the deformed body. Throws std::invalid_argument for bad options or
// mismatched corner lists.
cv::Mat render_body_image(const dic::SpecklePattern& pattern, const BlockCorners& blocks,
                          const BodyImageOptions& options);

}  // namespace kolsky::pipelines
