// Kirana .SVF by the published layout (docs/dic.md): files assembled here from the field
// table, with a frame table whose offsets are neither contiguous nor in order, the setup XML's
// rate, exposure and delay, and every bad case refused naming the file and the field. The
// guessed layout of before issue 28 is still read, with a warning.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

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

using testing::svf::kFrameAt;
using testing::svf::kFrames;
using testing::svf::kHeight;
using testing::svf::kInfoAt;
using testing::svf::kSeqAt;
using testing::svf::kWidth;
using testing::svf::published_svf;
using testing::svf::SvfFile;
constexpr double kTimeTolerance_s = 1e-15;  // times are computed, not measured

const std::string kSetupXml =
    "<?xml version=\"1.0\"?>\n<Setup><Camera>Kirana</Camera><Acquisition>"
    "<FrameRate>5000000</FrameRate><BitDepth>10</BitDepth><Exposure unit=\"ns\">100</Exposure>"
    "<TriggerDelay>2 us</TriggerDelay></Acquisition></Setup>";

class Svf : public testing::ContainerTest {
 protected:
  Svf() : ContainerTest("kolsky_svf_") {}
  static std::string error_of(const fs::path& file) {
    return ContainerTest::error_of(file, kFrames - 1);
  }
};

TEST_F(Svf, PublishedLayoutFramesAtTheirOwnOffsets) {
  const SvfFile f = published_svf(kSetupXml);
  const fs::path file = dir_ / "shot.SVF";
  f.b.write(file);
  const ContainerInfo info = read_container_info(file);
  EXPECT_EQ(info.format, "Kirana SVF");
  EXPECT_EQ(info.width_px, kWidth);
  EXPECT_EQ(info.height_px, kHeight);
  EXPECT_EQ(info.frame_count, kFrames);
  EXPECT_EQ(info.bit_depth, 10);
  EXPECT_TRUE(info.warnings.empty()) << info.warnings.front();
  ASSERT_TRUE(info.frame_rate_Hz);
  EXPECT_DOUBLE_EQ(*info.frame_rate_Hz, 5e6);
  ASSERT_TRUE(info.exposure_s);
  EXPECT_NEAR(*info.exposure_s, 100e-9, kTimeTolerance_s);
  ASSERT_EQ(info.frame_time_s.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(info.time_origin, "trigger");
  for (int k = 0; k < kFrames; ++k)
    EXPECT_NEAR(info.frame_time_s[k], 2e-6 + k * 2e-7, kTimeTolerance_s);
  // Through the sequence functions, as `kolsky dic --frames shot.SVF` reads it.
  const auto seq = expand_sequence({file.string()});
  ASSERT_EQ(seq.size(), static_cast<std::size_t>(kFrames));
  std::vector<std::string> warnings;
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_TRUE(same_image(read_frame(seq[k], &warnings), f.frames[k])) << "frame " << k;
    ASSERT_TRUE(container_frame_time(seq[k]));
    EXPECT_NEAR(*container_frame_time(seq[k]), info.frame_time_s[k], kTimeTolerance_s);
  }
  EXPECT_TRUE(warnings.empty());
}

TEST_F(Svf, SetupWithoutRateWarnsAndGivesNoTimes) {
  const SvfFile f = published_svf("<?xml version=\"1.0\"?><Setup><Exposure>100</Exposure></Setup>");
  f.b.write(dir_ / "k.svf");
  const ContainerInfo info = read_container_info(dir_ / "k.svf");
  EXPECT_FALSE(info.frame_rate_Hz);
  EXPECT_TRUE(info.frame_time_s.empty());
  EXPECT_FALSE(info.exposure_s);  // a time without a unit is not guessed
  ASSERT_EQ(info.warnings.size(), 2u);
  EXPECT_THAT(info.warnings[0], HasSubstr("no unit"));
  EXPECT_THAT(info.warnings[1], HasSubstr("no frame rate"));
  EXPECT_TRUE(same_image(read_container_frame(dir_ / "k.svf", 1, nullptr), f.frames[1]));
}

TEST_F(Svf, BadFilesNamedByField) {
  struct Case {
    const char* name;
    std::function<void(Bytes&)> spoil;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"truncated",
       [](Bytes& b) {
         b = [&] {
           Bytes t;
           t.text(0, b.str().substr(0, kFrameAt[0] + 10));
           return t;
         }();
       },
       {"image-sequence entry 0 (frame offset 2600)", "past the end"}},
      {"compressed", [](Bytes& b) { b.u16(kInfoAt + 16, 1); }, {"compression type 1"}},
      {"8-bit", [](Bytes& b) { b.u16(kInfoAt + 14, 1); }, {"bytes per pixel", "8-bit"}},
      {"frame offset past the end",
       [](Bytes& b) { b.u32(kSeqAt + 8 + 4, 1u << 30); },
       {"image-sequence entry 1 (frame offset", "past the end"}},
      {"image info past the end",
       [](Bytes& b) { b.u64(40, 1ull << 40); },
       {"image-info block", "past the end"}},
      {"frame smaller than its pixels",
       [](Bytes& b) { b.u32(kSeqAt + 16, 100); },
       {"image-sequence entry 2 (frame size)", "needs 216"}},
      {"short frame table", [](Bytes& b) { b.u32(48, 8); }, {"image-sequence size"}},
      {"header cut",
       [](Bytes& b) {
         Bytes t;
         t.text(0, b.str().substr(0, 30));
         b = t;
       },
       {"past the end"}},
  };
  for (const auto& c : cases) {
    SvfFile f = published_svf(kSetupXml);
    c.spoil(f.b);
    const fs::path file = dir_ / (std::string(c.name) + ".svf");
    f.b.write(file);
    const std::string what = error_of(file);
    EXPECT_THAT(what, HasSubstr(file.string())) << c.name;
    for (const auto& e : c.expect) EXPECT_THAT(what, HasSubstr(e)) << c.name;
  }
}

TEST_F(Svf, GuessedLayoutStillReadWithAWarning) {
  // The layout Kolsky assumed before issue 28: header of unknown content, XML, frames at the end.
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<Setup><Width>12</Width><Height>9</Height>"
      "<NumberOfFrames>2</NumberOfFrames><FrameRate>500000</FrameRate></Setup>\n";
  Bytes b;
  b.text(0, "OLD-HEADER");
  b.text(64, xml);
  const cv::Mat f0 = test_frame16(kWidth, kHeight, 4), f1 = test_frame16(kWidth, kHeight, 5);
  const std::size_t data = 64 + xml.size();
  b.pixels16(data, f0);
  b.pixels16(data + 2 * kWidth * kHeight, f1);
  b.write(dir_ / "old.svf");
  const ContainerInfo info = read_container_info(dir_ / "old.svf");
  EXPECT_EQ(info.frame_count, 2);
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_THAT(info.warnings[0], HasSubstr("guessed"));
  std::vector<std::string> warnings;
  EXPECT_TRUE(same_image(read_frame({dir_ / "old.svf", 1}, &warnings), f1));
  ASSERT_FALSE(warnings.empty());
  EXPECT_THAT(warnings[0], HasSubstr("old.svf"));
  // Neither layout: refused by name.
  Bytes junk;
  junk.fill(0, 500, 0x11);
  junk.write(dir_ / "junk.svf");
  EXPECT_THAT(error_of(dir_ / "junk.svf"), HasSubstr("not an SVF file"));
}

}  // namespace
}  // namespace kolsky::dic
