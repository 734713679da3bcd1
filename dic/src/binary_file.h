#pragma once
// Little-endian fields of a binary camera file, read at their offsets. Every read names the
// file, the format and the field; a field that does not lie inside the file is a
// data::InputError saying so, never a short read.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace kolsky::dic::detail {

class BinaryFile {
 public:
  // `format` prefixes every message ("SVF", "CINE", ...). Missing, empty or unreadable files
  // are InputErrors.
  BinaryFile(const std::filesystem::path& path, std::string format);
  std::uint64_t size() const { return size_; }
  std::string name() const { return path_.string(); }

  std::uint16_t u16(std::uint64_t offset, const std::string& field);
  std::uint32_t u32(std::uint64_t offset, const std::string& field);
  std::int32_t i32(std::uint64_t offset, const std::string& field);
  std::uint64_t u64(std::uint64_t offset, const std::string& field);
  // `count` bytes from `offset`; the whole range must lie inside the file.
  std::vector<unsigned char> bytes(std::uint64_t offset, std::uint64_t count,
                                   const std::string& field);
  // Throws InputError(file, 0, field, "FORMAT: why").
  [[noreturn]] void fail(const std::string& field, const std::string& why) const;
  // Fails unless [offset, offset + count) lies inside the file.
  void require_inside(std::uint64_t offset, std::uint64_t count, const std::string& field) const;

 private:
  std::filesystem::path path_;
  std::string format_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

// Pixels of one frame to a CV_16U image (CV_8U when bits == 8), row by row from `data`.
// bits 8: one byte a pixel; 16: little-endian uint16; 10 and 12: packed most significant bit
// first (12-bit: two pixels in three bytes, the first pixel's high 8 bits in the first byte).
// `bottom_up`: the first stored row is the image's last.
cv::Mat unpack_frame(const std::vector<unsigned char>& data, int width, int height, int bits,
                     bool bottom_up = false);
// Bytes a frame of width x height pixels takes at `bits` per pixel (rounded up to a byte).
std::uint64_t frame_bytes(int width, int height, int bits);

}  // namespace kolsky::dic::detail
