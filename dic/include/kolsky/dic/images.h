#pragma once
// Frames for DIC. Grey 8- or 16-bit pixels are kept as they are (10- and 12-bit data stay in
// their 16-bit containers, never reduced to 8 bits); colour images are converted to grey with
// a warning. Formats: what OpenCV's imgcodecs reads (TIFF single and multi-page, PNG, JPEG,
// ...) and the Kirana .SVF container (layout assumed, see docs/dic.md). Every failure throws
// data::InputError naming the file.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace kolsky::dic {

// One frame: a file and, for multi-frame files (multi-page TIFF, SVF), the page.
struct FrameSource {
  std::filesystem::path path;
  int page = 0;
  std::string name() const;  // "path" or "path[page]"
};

// Reads one frame as a one-channel CV_8U or CV_16U image.
cv::Mat read_frame(const FrameSource& source, std::vector<std::string>* warnings);
// Number of frames in a file: pages of a TIFF, frames of an SVF, else 1.
int frame_count(const std::filesystem::path& path);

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

// Kirana .SVF (assumed layout, not yet checked against camera files): a binary header of
// unknown content, an XML setup block (<?xml ... ?> to the end of its root element) giving
// <Width>, <Height>, <NumberOfFrames> and optionally <FrameRate> (Hz) and <BitDepth>, and the
// frames as little-endian uint16, row-major, packed contiguously at the end of the file.
struct SvfInfo {
  int width = 0, height = 0, frames = 0, bit_depth = 16;
  double frame_rate_Hz = 0.0;  // 0 when the XML gives none
  std::string xml;
  std::uint64_t data_offset = 0;
};
SvfInfo read_svf_info(const std::filesystem::path& path);
cv::Mat read_svf_frame(const std::filesystem::path& path, int index);
// Writes the assumed layout (for tests and for converting sequences): a 64-byte header, the
// XML block, then the frames (all CV_16U of one size).
void write_svf(const std::filesystem::path& path, const std::vector<cv::Mat>& frames,
               double frame_rate_Hz, int bit_depth);

}  // namespace kolsky::dic
