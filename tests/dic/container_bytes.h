#pragma once
// Test files assembled byte by byte from a format's published description (never by a
// Kolsky writer): little-endian fields put at absolute offsets, the file grown as needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "kolsky/data/error.h"
#include "kolsky/dic/camera_files.h"

namespace kolsky::dic::testing {

// A scratch folder per test (NAME_TEST under the temporary directory), and the message a
// container reader throws for a file.
class ContainerTest : public ::testing::Test {
 protected:
  explicit ContainerTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // The message of the InputError reading `file` (its info, then frame `last_frame`) throws;
  // "" when it reads.
  static std::string error_of(const std::filesystem::path& file, int last_frame) {
    try {
      read_container_info(file);
      read_container_frame(file, last_frame, nullptr);
    } catch (const data::InputError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

class Bytes {
 public:
  void u8(std::size_t at, unsigned v) { put(at, v, 1); }
  void u16(std::size_t at, std::uint64_t v) { put(at, v, 2); }
  void u32(std::size_t at, std::uint64_t v) { put(at, v, 4); }
  void u64(std::size_t at, std::uint64_t v) { put(at, v, 8); }
  void text(std::size_t at, const std::string& s) {
    grow(at + s.size());
    std::copy(s.begin(), s.end(), data_.begin() + static_cast<std::ptrdiff_t>(at));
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

// Pixels packed most significant bit first, `bits` each, row by row: for 12 bits two pixels
// a, b in three bytes a[11:4], a[3:0]b[11:8], b[7:0] (Photron MRAW, Phantom P12L).
inline std::string packed_msb_first(const cv::Mat& m, int bits) {
  std::string out;
  unsigned long long acc = 0;
  int held = 0;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      acc = acc << bits | m.at<std::uint16_t>(r, c);
      held += bits;
      while (held >= 8) {
        held -= 8;
        out.push_back(static_cast<char>((acc >> held) & 0xff));
      }
    }
  if (held > 0) out.push_back(static_cast<char>((acc << (8 - held)) & 0xff));
  return out;
}

// 8-bit pixels (values < 256 of a CV_16U image), one byte each, row by row.
inline std::string bytes8(const cv::Mat& m) {
  std::string out;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) out.push_back(static_cast<char>(m.at<std::uint16_t>(r, c)));
  return out;
}

// Little-endian uint16 pixels, row by row.
inline std::string bytes16(const cv::Mat& m) {
  std::string out;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const auto v = m.at<std::uint16_t>(r, c);
      out.push_back(static_cast<char>(v & 0xff));
      out.push_back(static_cast<char>(v >> 8));
    }
  return out;
}

namespace svf {

constexpr int kWidth = 12, kHeight = 9, kFrames = 3;

// Offsets of the blocks in the test file; frames deliberately out of order, with gaps.
constexpr std::size_t kXmlAt = 100, kMetaAt = 700, kInfoAt = 800, kSeqAt = 900;
constexpr std::size_t kFrameAt[kFrames] = {2600, 1000, 1700};

struct SvfFile {
  Bytes b;
  std::vector<cv::Mat> frames;
};

// A Kirana SVF by the published layout (docs/dic.md), kFrames frames of kWidth x kHeight at
// kFrameAt (out of order, garbage between them), or `frames` when given (any size, one each).
inline SvfFile published_svf(const std::string& xml, std::vector<cv::Mat> frames = {}) {
  SvfFile f;
  Bytes& b = f.b;
  const bool given = !frames.empty();
  if (!given)
    for (int k = 0; k < kFrames; ++k) frames.push_back(test_frame16(kWidth, kHeight, k + 1, 1023));
  const int n = static_cast<int>(frames.size());
  const int w = frames[0].cols, h = frames[0].rows;
  const std::size_t frame_size = 2ull * w * h;
  b.text(0, std::string("FVS\0", 4));
  b.u32(4, 60);  // header size
  b.u32(8, 1);   // version
  b.u32(12, xml.size());
  b.u64(16, kXmlAt);
  b.u32(24, 32);  // metadata: content not interpreted
  b.u64(28, kMetaAt);
  b.u32(36, 18);
  b.u64(40, kInfoAt);
  b.u32(48, 8 * n);
  b.u64(52, kSeqAt);
  b.text(kXmlAt, xml);
  b.fill(kMetaAt, 32, 0x5a);
  b.u32(kInfoAt, n);
  b.u32(kInfoAt + 4, w);
  b.u32(kInfoAt + 8, h);
  b.u16(kInfoAt + 12, 10);  // the field the public reader reads before the bytes per pixel
  b.u16(kInfoAt + 14, 2);   // bytes per pixel
  b.u16(kInfoAt + 16, 0);   // compression type
  for (int k = 0; k < n; ++k) {
    // Given frames: last frame first, 40 bytes of garbage before each.
    const std::size_t at =
        given ? kSeqAt + 8 * n + 40 + (n - 1 - k) * (frame_size + 40) : kFrameAt[k];
    b.u32(kSeqAt + 8 * k, frame_size);
    b.u32(kSeqAt + 8 * k + 4, at);
    b.fill(at - 40, 40, 0xee);
    b.pixels16(at, frames[k]);
  }
  b.fill(b.size(), 64, 0xee);  // and a trailer
  f.frames = std::move(frames);
  return f;
}

}  // namespace svf

}  // namespace kolsky::dic::testing
