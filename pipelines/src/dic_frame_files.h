#pragma once
// Internal: the per-frame files of the DIC stage: frame_NNNN.csv and the PNG contour pictures.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "dic_crack_record.h"
#include "kolsky/dic/correlate.h"
#include "kolsky/dic/sequence.h"

namespace kolsky::pipelines::detail {

// "0001" for frame 1.
std::string frame_name(int frame);

// Filled contours of the displacement magnitude, 12 levels with lines between them, drawn over
// the reference image (the fields are Lagrangian: at the points' reference positions), with the
// frame's cracks. Written atomically.
void write_png(const std::filesystem::path& path, const cv::Mat& reference, const dic::Grid& grid,
               const dic::FrameOutput& out, const DicCrackRecord& cracks);

// x_px,y_px,u_px,v_px,exx,eyy,exy,cc,valid: one row per grid point. Written atomically.
void write_csv(const std::filesystem::path& path, const dic::Grid& grid,
               const dic::FrameOutput& out);

}  // namespace kolsky::pipelines::detail
