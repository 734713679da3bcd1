#pragma once
// Frames for DIC. Grey 8- or 16-bit pixels are kept as they are (10- and 12-bit data stay in
// their 16-bit containers, never reduced to 8 bits); colour images are converted to grey with
// a warning. Formats: what OpenCV's imgcodecs reads (TIFF single and multi-page, PNG, JPEG,
// ...) and the camera containers of camera_files.h (Kirana .SVF, ...). Every failure throws
// data::InputError naming the file.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace kolsky::dic {

// One frame: a file and, for multi-frame files (multi-page TIFF, camera containers), the page
// (the frame index in the container).
struct FrameSource {
  std::filesystem::path path;
  int page = 0;
  std::string name() const;  // "path" or "path[page]"
};

// Reads one frame as a one-channel CV_8U or CV_16U image.
cv::Mat read_frame(const FrameSource& source, std::vector<std::string>* warnings);
// Number of frames in a file: pages of a TIFF, frames of a camera container, else 1.
int frame_count(const std::filesystem::path& path);
// The time of a frame in s as its container gives it (camera_files.h), else nullopt.
std::optional<double> container_frame_time(const FrameSource& source);

// Sequences. Multi-frame files contribute all their frames, in order.
std::vector<FrameSource> sequence_from_list(const std::vector<std::filesystem::path>& files);
// `pattern`: a path whose file name may contain * and ? (sorted by name); no match is an error.
std::vector<FrameSource> sequence_from_glob(const std::string& pattern);
// `pattern` with one printf integer field, e.g. frame_%04d.tif, from `first`. count < 0: up to
// the first missing index (at least one frame); count >= 0: exactly count frames, a missing one
// is an error naming it.
std::vector<FrameSource> sequence_from_pattern(const std::string& pattern, int first, int count);
// A list entry with * or ? is a glob, one with a printf field (%d, %04d) a numbered pattern
// from 0 (or 1 when 0 is absent), else a file.
std::vector<FrameSource> expand_sequence(const std::vector<std::string>& entries);

// Frame times: first + i / rate, or read from a text file with one time in seconds per line
// (blank lines, '#' comments and a header line "time_s" allowed); fewer times than frames, or
// a value that is not a number, is an InputError naming file and line.
std::vector<double> frame_times_from_rate(int count, double frame_rate_Hz, double first_s = 0.0);
std::vector<double> read_frame_times(const std::filesystem::path& file, int count);

}  // namespace kolsky::dic
