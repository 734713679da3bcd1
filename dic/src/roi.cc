#include "kolsky/dic/roi.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "kolsky/data/geometry.h"

namespace kolsky::dic {

Roi make_roi(const cv::Mat& mask) {
  if (mask.empty() || mask.channels() != 1) {
    throw std::invalid_argument("ROI mask must be a non-empty one-channel image");
  }
  Roi roi;
  cv::Mat nonzero = mask != 0;
  roi.mask = nonzero;
  roi.region_count = cv::connectedComponents(nonzero, roi.labels, 8, CV_32S) - 1;
  return roi;
}

Roi whole_frame_roi(int width_px, int height_px) {
  return make_roi(cv::Mat(height_px, width_px, CV_8U, cv::Scalar(255)));
}

cv::Mat specimen_mask(const data::Specimen& specimen, const data::Camera& camera, int width_px,
                      int height_px) {
  cv::Mat mask(height_px, width_px, CV_8U, cv::Scalar(0));
  for (int r = 0; r < height_px; ++r) {
    auto* row = mask.ptr<unsigned char>(r);
    for (int c = 0; c < width_px; ++c) {
      const data::Point2 p{(c - camera.specimen_centre_px.x) * camera.pixel_size_m,
                           -(r - camera.specimen_centre_px.y) * camera.pixel_size_m};
      if (data::inside_material(specimen, p)) row[c] = 255;
    }
  }
  return mask;
}

}  // namespace kolsky::dic
