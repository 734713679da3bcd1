// Photron .mraw with its .cih (key : value text) or .cihx (XML): 8-, 10-, 12- and 16-bit
// frames packed as the description says (written here, not by a Kolsky writer), frame times
// from Record Rate(fps) and Start Frame, and the refusals (colour, other file formats,
// truncated pixels, missing halves) naming the file and the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "container_bytes.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/camera_files.h"
#include "kolsky/dic/images.h"

namespace kolsky::dic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::same_image;
using testing::test_frame16;

constexpr int kWidth = 10, kHeight = 6, kFrames = 3;  // 10 x 6 x 10 bits ends on a byte
constexpr double kTimeTolerance_s = 1e-15;

class Mraw : public testing::ContainerTest {
 protected:
  Mraw() : ContainerTest("kolsky_mraw_") {}
  // Frames at `bits` (values below 2^bits) packed into NAME.mraw; returns them.
  std::vector<cv::Mat> write_mraw(const std::string& name, int bits, int frames = kFrames) {
    std::vector<cv::Mat> out;
    std::string data;
    for (int k = 0; k < frames; ++k) {
      out.push_back(test_frame16(kWidth, kHeight, k + 3, (1 << bits) - 1));
      data += bits == 8    ? testing::bytes8(out.back())
              : bits == 16 ? testing::bytes16(out.back())
                           : testing::packed_msb_first(out.back(), bits);
    }
    std::ofstream(dir_ / (name + ".mraw"), std::ios::binary) << data;
    return out;
  }
  void write_cih(const std::string& name, int bits, const std::string& extra = "",
                 const std::string& colour = "Mono") {
    std::ofstream(dir_ / (name + ".cih"))
        << "#Camera Information Header\r\nCamera Type : FASTCAM SA-Z\r\n"
        << "Record Rate(fps) : 100000\r\nShutter Speed(s) : 1/200000\r\n"
        << "Total Frame : " << kFrames << "\r\nStart Frame : -1\r\n"
        << "Image Width : " << kWidth << "\r\nImage Height : " << kHeight << "\r\n"
        << "Color Type : " << colour << "\r\nColor Bit : " << bits << "\r\n"
        << "File Format : MRaw\r\nEffectiveBit Depth : " << bits << "\r\n"
        << "EffectiveBit Side : Lower\r\n"
        << extra << "\r\n";
  }
  static std::string error_of(const fs::path& file) { return ContainerTest::error_of(file, 0); }
};

TEST_F(Mraw, EveryDepthFromTheCih) {
  for (const int bits : {8, 10, 12, 16}) {
    const std::string name = "rec" + std::to_string(bits);
    const auto frames = write_mraw(name, bits);
    write_cih(name, bits);
    const ContainerInfo info = read_container_info(dir_ / (name + ".cih"));
    EXPECT_EQ(info.width_px, kWidth);
    EXPECT_EQ(info.height_px, kHeight);
    EXPECT_EQ(info.frame_count, kFrames);
    EXPECT_EQ(info.bit_depth, bits);
    ASSERT_TRUE(info.frame_rate_Hz);
    EXPECT_DOUBLE_EQ(*info.frame_rate_Hz, 1e5);
    ASSERT_TRUE(info.exposure_s);
    EXPECT_NEAR(*info.exposure_s, 5e-6, kTimeTolerance_s);
    EXPECT_EQ(info.time_origin, "trigger");
    ASSERT_EQ(info.frame_time_s.size(), 3u);
    for (int k = 0; k < kFrames; ++k)
      EXPECT_NEAR(info.frame_time_s[k], (k - 1) * 1e-5, kTimeTolerance_s) << bits;
    // The .mraw named instead of the .cih finds its header; every frame at its place.
    const auto seq = expand_sequence({(dir_ / (name + ".mraw")).string()});
    ASSERT_EQ(seq.size(), static_cast<std::size_t>(kFrames));
    for (int k = 0; k < kFrames; ++k) {
      const cv::Mat m = read_frame(seq[k], nullptr);
      cv::Mat expected = frames[k];
      if (bits == 8) expected.convertTo(expected, CV_8U);
      EXPECT_TRUE(same_image(m, expected)) << bits << "-bit frame " << k;
    }
  }
}

TEST_F(Mraw, CihxXmlHeader) {
  const auto frames = write_mraw("x", 12);
  std::ofstream(dir_ / "x.cihx", std::ios::binary)
      << std::string("\x01\x02\x03\x04binary prefix", 17)
      << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<cih>\n"
         "<fileInfo><date>2026/01/01</date></fileInfo>\n"
         "<recordInfo><recordRate>250000</recordRate><shutterSpeed>0.000002</shutterSpeed>"
         "</recordInfo>\n<frameInfo><totalFrame>3</totalFrame><startFrame>0</startFrame>"
         "<recordedFrame>3</recordedFrame></frameInfo>\n"
         "<imageDataInfo><resolution><width>10</width><height>6</height></resolution>"
         "<colorInfo><type>Mono</type><bit>12</bit></colorInfo>"
         "<effectiveBit><depth>12</depth><side>Lower</side></effectiveBit></imageDataInfo>\n"
         "<imageFileInfo><fileFormat>MRaw</fileFormat></imageFileInfo>\n</cih>\n";
  const ContainerInfo info = read_container_info(dir_ / "x.cihx");
  EXPECT_EQ(info.format, "Photron MRAW (.cihx)");
  EXPECT_EQ(info.frame_count, 3);
  EXPECT_DOUBLE_EQ(info.frame_rate_Hz.value_or(0), 2.5e5);
  EXPECT_NEAR(info.exposure_s.value_or(0), 2e-6, kTimeTolerance_s);
  EXPECT_NEAR(info.frame_time_s.at(2), 8e-6, kTimeTolerance_s);
  EXPECT_TRUE(same_image(read_container_frame(dir_ / "x.cihx", 2, nullptr), frames[2]));
}

TEST_F(Mraw, RefusalsNameFileAndKey) {
  write_mraw("c", 8);
  write_cih("c", 8, "", "Color");
  EXPECT_THAT(error_of(dir_ / "c.cih"), HasSubstr("Color Type 'Color': colour"));
  write_mraw("c24", 8);
  write_cih("c24", 24);
  EXPECT_THAT(error_of(dir_ / "c24.cih"), HasSubstr("Color Bit 24: a colour recording"));
  write_mraw("b", 12);
  write_cih("b", 14);
  EXPECT_THAT(error_of(dir_ / "b.cih"), HasSubstr("Color Bit 14"));
  write_mraw("t", 12, kFrames - 1);  // a frame short
  write_cih("t", 12);
  const std::string truncated = error_of(dir_ / "t.cih");
  EXPECT_THAT(truncated, HasSubstr((dir_ / "t.mraw").string()));
  EXPECT_THAT(truncated, HasSubstr("Total Frame"));
  EXPECT_THAT(truncated, HasSubstr("truncated"));
  write_mraw("f", 8);
  std::ofstream(dir_ / "f.cih") << "Image Width : 10\nImage Height : 6\nTotal Frame : 3\n"
                                   "Color Bit : 8\nFile Format : TIFF\n";
  EXPECT_THAT(error_of(dir_ / "f.cih"), HasSubstr("File Format 'TIFF'"));
  std::ofstream(dir_ / "w.cih") << "Image Width : ten\nImage Height : 6\nTotal Frame : 3\n"
                                   "Color Bit : 8\n";
  write_mraw("w", 8);
  const std::string width = error_of(dir_ / "w.cih");
  EXPECT_THAT(width, HasSubstr("w.cih:1"));
  EXPECT_THAT(width, HasSubstr("not an integer: 'ten'"));
  write_mraw("alone", 8);
  EXPECT_THAT(error_of(dir_ / "alone.mraw"), HasSubstr("no .cih or .cihx beside it"));
  write_cih("nopix", 8);
  EXPECT_THAT(error_of(dir_ / "nopix.cih"), HasSubstr("no .mraw beside it"));
}

}  // namespace
}  // namespace kolsky::dic
