#pragma once
// High-speed camera containers read by their published layouts (docs/dic.md, "Camera files"):
// Kirana .SVF, Photron .mraw with its .cih / .cihx header, Phantom .cine. Monochrome frames
// only; colour, compressed data and depths a format does not define are refused by name. Every
// failure is a data::InputError naming the file and the field (with its offset for binary
// fields). images.h's read_frame / frame_count / expand_sequence use these for such files.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace kolsky::dic {

// What a container holds, in the container's own terms where it has them.
struct ContainerInfo {
  std::string format;                // "Kirana SVF", "Photron MRAW", "Phantom CINE", ...
  std::filesystem::path pixel_file;  // the file holding the pixels (the .mraw of a .cih)
  int width_px = 0, height_px = 0, frame_count = 0;
  int bit_depth = 0;    // significant bits per pixel
  std::string storage;  // how a pixel is stored, e.g. "12-bit packed, big-endian"
  std::optional<double> frame_rate_Hz;
  std::optional<double> exposure_s;
  // Per frame, in s, relative to the trigger when the container says where it is (see
  // time_origin); empty when the container gives no rate or time stamps.
  std::vector<double> frame_time_s;
  std::string time_origin;  // "trigger" or "first frame"; empty without times
  // Further fields as the container names them (for `kolsky frames`), in file order.
  std::vector<std::pair<std::string, std::string>> fields;
  // Said once per file: a fallback layout, an assumption the reader had to make.
  std::vector<std::string> warnings;
};

// True for the extensions of the containers above (.svf, .mraw, .cih, .cihx, .cine; any case).
bool is_camera_container(const std::filesystem::path& path);
// Header fields only; checks that every frame lies inside the file.
ContainerInfo read_container_info(const std::filesystem::path& path);
// Frame `index` (0-based, in recording order) as CV_8U (8-bit data) or CV_16U, rows top-down.
// The container's warnings and any of this frame's go to `warnings` when given.
cv::Mat read_container_frame(const std::filesystem::path& path, int index,
                             std::vector<std::string>* warnings);

}  // namespace kolsky::dic
