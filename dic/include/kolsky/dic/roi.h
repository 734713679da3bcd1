#pragma once
// Region of interest: a mask over the reference image, split into connected regions that are
// correlated separately (as in Ncorr).
#include <opencv2/core.hpp>

#include "kolsky/data/settings.h"
#include "kolsky/data/specimen.h"

namespace kolsky::dic {

struct Roi {
  cv::Mat mask;    // CV_8U, 255 inside, 0 outside; size of the reference image
  cv::Mat labels;  // CV_32S, 0 outside, 1 .. region_count inside (8-connected components)
  int region_count = 0;
};

// Any non-zero pixel of `mask` (one channel, 8 or 16 bit) is inside. Throws
// std::invalid_argument for an empty or multi-channel mask.
Roi make_roi(const cv::Mat& mask);
Roi whole_frame_roi(int width_px, int height_px);

// The specimen material (outline minus flaws) in image pixels: pixel (col, row) is inside when
// its centre, placed by the camera (x = (col - centre_x) * pixel_size, y = -(row - centre_y) *
// pixel_size: image y downward, specimen y upward), lies in data::inside_material().
cv::Mat specimen_mask(const data::Specimen& specimen, const data::Camera& camera, int width_px,
                      int height_px);

}  // namespace kolsky::dic
