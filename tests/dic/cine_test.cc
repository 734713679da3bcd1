// Phantom .cine by Vision Research's published structures (docs/dic.md): files assembled here
// (CINEFILEHEADER, BITMAPINFOHEADER, a SETUP with its "ST" marker, the image offsets, an
// annotation block before each image), 8/16-bit with bottom-up and top-down rows, packed
// 10- and 12-bit, frame times from FrameRate and FirstImageNo, and the refusals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "container_bytes.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/camera_files.h"
#include "kolsky/dic/images.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;
using testing::Bytes;
using ::testing::HasSubstr;
using testing::same_image;
using testing::test_frame16;

constexpr int kWidth = 8, kHeight = 5, kFrames = 3;
constexpr std::size_t kBitmapAt = 44, kSetupAt = 84, kSetupLength = 1000, kOffsetsAt = 1200;
constexpr double kTimeTolerance_s = 1e-15;

struct CineFile {
  Bytes b;
  std::vector<cv::Mat> frames;  // top-down, as the reader returns them
};

// `bits` 8 or 16 (biCompression 0), 10 (256) or 12 (1024); `top_down` writes biHeight < 0.
CineFile cine(int bits, bool top_down = false, std::uint32_t rate = 20000) {
  CineFile f;
  Bytes& b = f.b;
  b.text(0, "CI");
  b.u16(2, 44);                               // Headersize
  b.u16(4, 0);                                // Compression: grey
  b.u16(6, 1);                                // Version
  b.u32(8, static_cast<std::uint32_t>(-10));  // FirstMovieImage
  b.u32(12, 100);                             // TotalImageCount
  b.u32(16, static_cast<std::uint32_t>(-2));  // FirstImageNo: two images before the trigger
  b.u32(20, kFrames);                         // ImageCount
  b.u32(24, kBitmapAt);                       // OffImageHeader
  b.u32(28, kSetupAt);                        // OffSetup
  b.u32(32, kOffsetsAt);                      // OffImageOffsets
  b.u32(36, 1u << 31);                        // TriggerTime fractions: 0.5 s
  b.u32(40, 1767225600);                      // TriggerTime seconds
  b.u32(kBitmapAt, 40);                       // biSize
  b.u32(kBitmapAt + 4, kWidth);
  b.u32(kBitmapAt + 8, static_cast<std::uint32_t>(top_down ? -kHeight : kHeight));
  b.u16(kBitmapAt + 12, 1);  // biPlanes
  b.u16(kBitmapAt + 14, bits == 8 ? 8 : 16);
  b.u32(kBitmapAt + 16, bits == 10 ? 256 : bits == 12 ? 1024 : 0);
  b.text(kSetupAt + 140, "ST");
  b.u16(kSetupAt + 142, kSetupLength);
  b.u16(kSetupAt + 0, 999);                       // FrameRate16, superseded by FrameRate
  b.u32(kSetupAt + 768, rate);                    // FrameRate
  b.u32(kSetupAt + 772, 20);                      // Shutter, us
  b.u32(kSetupAt + 896, bits == 16 ? 14 : bits);  // RealBPP
  std::size_t at = kOffsetsAt + 8 * kFrames + 16;
  for (int k = 0; k < kFrames; ++k) {
    f.frames.push_back(test_frame16(kWidth, kHeight, k + 5, (1 << (bits == 16 ? 14 : bits)) - 1));
    cv::Mat stored = f.frames.back().clone();
    if (!top_down) cv::flip(f.frames.back(), stored, 0);  // bottom-up: last row first
    const std::string pixels = bits == 8    ? testing::bytes8(stored)
                               : bits == 16 ? testing::bytes16(stored)
                                            : testing::packed_msb_first(stored, bits);
    const std::size_t annotation = 8 + 4 * k;  // the block's size differs from image to image
    b.u64(kOffsetsAt + 8 * k, at);
    b.u32(at, annotation);
    b.fill(at + 4, annotation - 8, 0xaa);
    b.u32(at + annotation - 4, pixels.size());
    b.text(at + annotation, pixels);
    at += annotation + pixels.size() + 24;  // gaps between images
    b.fill(at - 24, 24, 0xee);
  }
  if (bits == 8) {
    for (auto& m : f.frames) m.convertTo(m, CV_8U);
  }
  return f;
}

class Cine : public testing::ContainerTest {
 protected:
  Cine() : ContainerTest("kolsky_cine_") {}
  static std::string error_of(const fs::path& file) {
    return ContainerTest::error_of(file, kFrames - 1);
  }
};

TEST_F(Cine, EveryDepthBothRowOrders) {
  for (const int bits : {8, 16, 10, 12}) {
    for (const bool top_down : {false, true}) {
      const CineFile f = cine(bits, top_down);
      const fs::path file =
          dir_ / cv::format("c%d%s.cine", bits, top_down ? "top_down" : "bottom_up");
      f.b.write(file);
      const ContainerInfo info = read_container_info(file);
      EXPECT_EQ(info.width_px, kWidth);
      EXPECT_EQ(info.height_px, kHeight);
      EXPECT_EQ(info.frame_count, kFrames);
      EXPECT_EQ(info.bit_depth, bits == 16 ? 14 : bits);  // RealBPP
      EXPECT_DOUBLE_EQ(info.frame_rate_Hz.value_or(0), 20000);
      EXPECT_NEAR(info.exposure_s.value_or(0), 20e-6, kTimeTolerance_s);
      ASSERT_EQ(info.frame_time_s.size(), 3u);
      EXPECT_EQ(info.time_origin, "trigger");
      for (int k = 0; k < kFrames; ++k)
        EXPECT_NEAR(info.frame_time_s[k], (k - 2) / 20000.0, kTimeTolerance_s);
      EXPECT_EQ(info.warnings.size(), bits == 10 ? 1u : 0u);  // P10 codes are not linearised
      const auto seq = expand_sequence({file.string()});
      ASSERT_EQ(seq.size(), 3u);
      for (int k = 0; k < kFrames; ++k)
        EXPECT_TRUE(same_image(read_frame(seq[k], nullptr), f.frames[k]))
            << bits << "-bit " << (top_down ? "top-down" : "bottom-up") << " image " << k;
    }
  }
}

TEST_F(Cine, PackedTwelveBitRoundTripsThroughTiff) {
  const CineFile f = cine(12);
  f.b.write(dir_ / "p.cine");
  for (int k = 0; k < kFrames; ++k) {
    const fs::path tif = dir_ / cv::format("p_%d.tif", k);
    ASSERT_TRUE(cv::imwrite(tif.string(), read_container_frame(dir_ / "p.cine", k, nullptr)));
    EXPECT_TRUE(same_image(cv::imread(tif.string(), cv::IMREAD_ANYDEPTH), f.frames[k])) << k;
  }
}

TEST_F(Cine, WithoutSetupMarkerNoRate) {
  CineFile f = cine(16);
  f.b.text(kSetupAt + 140, "XX");
  f.b.write(dir_ / "n.cine");
  const ContainerInfo info = read_container_info(dir_ / "n.cine");
  EXPECT_FALSE(info.frame_rate_Hz);
  EXPECT_TRUE(info.frame_time_s.empty());
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_THAT(info.warnings[0], HasSubstr("\"ST\" not found"));
  EXPECT_TRUE(same_image(read_container_frame(dir_ / "n.cine", 1, nullptr), f.frames[1]));
}

TEST_F(Cine, RefusalsNameFileAndField) {
  struct Case {
    const char* name;
    std::function<void(Bytes&)> spoil;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"jpeg", [](Bytes& b) { b.u16(4, 1); }, "Compression 1 (JPEG)"},
      {"cfa", [](Bytes& b) { b.u16(4, 2); }, "colour recordings are not read"},
      {"rgb", [](Bytes& b) { b.u16(kBitmapAt + 14, 24); }, "biBitCount 24: a colour recording"},
      {"rle", [](Bytes& b) { b.u32(kBitmapAt + 16, 1); }, "biCompression 1"},
      {"type", [](Bytes& b) { b.text(0, "XY"); }, "not a Phantom cine file"},
      {"offset", [](Bytes& b) { b.u64(kOffsetsAt + 16, 1ull << 33); }, "image 2 AnnotationSize"},
      {"table", [](Bytes& b) { b.u32(32, 1u << 30); }, "image offsets (OffImageOffsets)"},
      {"size", [](Bytes& b) { b.u32(kOffsetsAt + 8 * kFrames + 16 + 4, 0); }, "image 0 ImageSize"},
  };
  for (const auto& c : cases) {
    CineFile f = cine(16);
    c.spoil(f.b);
    const fs::path file = dir_ / (std::string(c.name) + ".cine");
    f.b.write(file);
    const std::string what = error_of(file);
    EXPECT_THAT(what, HasSubstr(file.string())) << c.name;
    EXPECT_THAT(what, HasSubstr(c.expect)) << c.name;
  }
  // Truncated inside the last image.
  const CineFile f = cine(12);
  Bytes cut;
  cut.text(0, f.b.str().substr(0, f.b.size() - 40));
  cut.write(dir_ / "cut.cine");
  EXPECT_THAT(error_of(dir_ / "cut.cine"), HasSubstr("image 2 pixels"));
}

}  // namespace
}  // namespace kolsky::dic
