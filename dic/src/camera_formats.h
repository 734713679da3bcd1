#pragma once
// One reader per camera container (svf.cc, svf_guessed.cc, mraw.cc, cine.cc); camera_files.cc
// chooses by extension. Contracts as in kolsky/dic/camera_files.h.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kolsky/dic/camera_files.h"

namespace kolsky::dic::detail {

// Kirana .SVF by the published layout (signature "FVS\0"); files without that signature go to
// the guessed layout of before issue 28, which warns.
ContainerInfo svf_info(const std::filesystem::path& path);
cv::Mat svf_frame(const std::filesystem::path& path, int index);
bool has_svf_signature(const std::filesystem::path& path);
// The guessed layout: an XML block giving Width, Height, NumberOfFrames, optionally FrameRate
// and BitDepth, then the frames as little-endian uint16 packed at the end of the file.
ContainerInfo svf_guessed_info(const std::filesystem::path& path);
cv::Mat svf_guessed_frame(const std::filesystem::path& path, int index);

// Photron: `path` is the .cih, .cihx or .mraw; the other half is found beside it.
ContainerInfo mraw_info(const std::filesystem::path& path);
cv::Mat mraw_frame(const std::filesystem::path& path, int index);

// Phantom .cine.
ContainerInfo cine_info(const std::filesystem::path& path);
cv::Mat cine_frame(const std::filesystem::path& path, int index);

// Frame times first_s + (first_number + k) / rate for k < count.
std::vector<double> times_at_rate(int count, double rate_Hz, double first_s, long first_number);
std::string format_number(double v);

}  // namespace kolsky::dic::detail
