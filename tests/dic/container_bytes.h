#pragma once
// Test files assembled byte by byte from a format's published description (never by a
// Kolsky writer): little-endian fields put at absolute offsets, the file grown as needed.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

namespace kolsky::dic::testing {

class Bytes {
 public:
  void u8(std::size_t at, unsigned v) { put(at, v, 1); }
  void u16(std::size_t at, std::uint64_t v) { put(at, v, 2); }
  void u32(std::size_t at, std::uint64_t v) { put(at, v, 4); }
  void u64(std::size_t at, std::uint64_t v) { put(at, v, 8); }
  void text(std::size_t at, const std::string& s) {
    grow(at + s.size());
    data_.replace(at, s.size(), s);
  }
  // Fills [at, at + n) with `value` (garbage between blocks, so that misplaced reads show).
  void fill(std::size_t at, std::size_t n, unsigned char value) {
    grow(at + n);
    for (std::size_t i = 0; i < n; ++i) data_[at + i] = static_cast<char>(value);
  }
  // A CV_16U image as little-endian uint16, row by row.
  void pixels16(std::size_t at, const cv::Mat& m) {
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c)
        u16(at + 2 * (static_cast<std::size_t>(r) * m.cols + c), m.at<std::uint16_t>(r, c));
  }
  std::size_t size() const { return data_.size(); }
  const std::string& str() const { return data_; }
  void write(const std::filesystem::path& p) const {
    std::ofstream out(p, std::ios::binary);
    out.write(data_.data(), static_cast<std::streamsize>(data_.size()));
  }

 private:
  void grow(std::size_t n) {
    if (data_.size() < n) data_.resize(n, '\0');
  }
  void put(std::size_t at, std::uint64_t v, int n) {
    grow(at + static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) data_[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
  }
  std::string data_;
};

// A 16-bit test frame whose every pixel differs from its neighbours and from other frames'.
inline cv::Mat test_frame16(int width, int height, int seed, int max_value = 65535) {
  cv::Mat m(height, width, CV_16U);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      m.at<std::uint16_t>(r, c) =
          static_cast<std::uint16_t>((r * 131 + c * 977 + seed * 7919) % (max_value + 1));
  return m;
}

inline bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

}  // namespace kolsky::dic::testing
