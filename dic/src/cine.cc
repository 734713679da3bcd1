// Phantom .cine by Vision Research's published structures (all little-endian):
// CINEFILEHEADER at 0 (44 bytes): u16 Type "CI", u16 Headersize, u16 Compression (0 grey,
// 1 JPEG, 2 raw colour-filter-array), u16 Version, i32 FirstMovieImage, u32 TotalImageCount,
// i32 FirstImageNo, u32 ImageCount, u32 OffImageHeader, u32 OffSetup, u32 OffImageOffsets,
// TIME64 TriggerTime (u32 fractions of 2^-32 s, u32 seconds since 1970).
// BITMAPINFOHEADER at OffImageHeader: u32 biSize, i32 biWidth, i32 biHeight (positive: rows
// bottom-up), u16 biPlanes, u16 biBitCount, u32 biCompression (0 uncompressed 8/16-bit,
// 256 10-bit packed, 1024 12-bit packed), u32 biSizeImage, ...
// SETUP at OffSetup, packed to 1 byte: the fields read are located by their offsets, and only
// when the SETUP's marker "ST" (offset 140) is there and its Length (u16 at 142) covers them:
// FrameRate16 (u16 at 0), FrameRate (u32 at 768), Shutter in us (u32 at 772), RealBPP (u32 at 896).
// At OffImageOffsets: ImageCount u64 pointers; at each, an annotation block whose first u32
// is its size (the last u32 of the block is the image size), then the pixels.
#include <cmath>

#include "binary_file.h"
#include "camera_formats.h"

namespace kolsky::dic::detail {

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kHeaderBytes = 44, kBitmapBytes = 40;
constexpr std::uint64_t kSetupMark = 140, kSetupLength = 142, kFrameRate16 = 0, kFrameRate = 768,
                        kShutter_us = 772, kRealBpp = 896;

struct Cine {
  ContainerInfo info;
  int bits = 0;  // as stored: 8, 16, 10 or 12 (packed)
  bool bottom_up = true;
  std::uint64_t offsets_at = 0;
};

Cine read_cine(BinaryFile& f) {
  f.require_inside(0, kHeaderBytes, "CINEFILEHEADER");
  const auto type = f.bytes(0, 2, "Type");
  if (type[0] != 'C' || type[1] != 'I') f.fail("Type", "not \"CI\": not a Phantom cine file");
  Cine c;
  ContainerInfo& info = c.info;
  info.format = "Phantom CINE";
  info.pixel_file = f.name();
  const std::uint16_t compression = f.u16(4, "Compression");
  if (compression == 1)
    f.fail("Compression", "Compression 1 (JPEG): compressed cines are not read");
  if (compression == 2) {
    f.fail("Compression",
           "Compression 2 (raw colour-filter-array images): colour recordings "
           "are not read (monochrome only)");
  }
  if (compression != 0) f.fail("Compression", "Compression " + std::to_string(compression));
  const std::int32_t first_image_no = f.i32(16, "FirstImageNo");
  const std::uint32_t count = f.u32(20, "ImageCount");
  const std::uint32_t off_bitmap = f.u32(24, "OffImageHeader");
  const std::uint32_t off_setup = f.u32(28, "OffSetup");
  c.offsets_at = f.u32(32, "OffImageOffsets");
  if (count == 0 || count > (1u << 26)) f.fail("ImageCount", std::to_string(count) + " images");
  f.require_inside(off_bitmap, kBitmapBytes, "BITMAPINFOHEADER (OffImageHeader)");
  f.require_inside(c.offsets_at, 8ull * count, "image offsets (OffImageOffsets)");
  const std::int32_t width = f.i32(off_bitmap + 4, "biWidth");
  const std::int32_t height = f.i32(off_bitmap + 8, "biHeight");
  const std::uint16_t bit_count = f.u16(off_bitmap + 14, "biBitCount");
  const std::uint32_t bi_compression = f.u32(off_bitmap + 16, "biCompression");
  if (width <= 0 || width > 65536 || height == 0 || std::abs(height) > 65536)
    f.fail("biWidth", "image size " + std::to_string(width) + " x " + std::to_string(height));
  if (bit_count == 24 || bit_count == 48) {
    f.fail("biBitCount", "biBitCount " + std::to_string(bit_count) +
                             ": a colour recording, not read (monochrome only)");
  }
  if (bi_compression == 0) {
    if (bit_count != 8 && bit_count != 16)
      f.fail("biBitCount",
             "biBitCount " + std::to_string(bit_count) + ": only 8 or 16 uncompressed");
    c.bits = bit_count;
    info.storage = bit_count == 8 ? "8-bit" : "16-bit little-endian";
  } else if (bi_compression == 256) {
    c.bits = 10;
    info.storage = "10-bit packed (P10), most significant bit first";
    info.warnings.push_back(
        f.name() +
        ": CINE 10-bit packed images (biCompression 256) hold the camera's 10-bit "
        "codes, which Phantom maps to 12-bit values by a look-up table Kolsky does "
        "not apply: values are the codes, not linear intensities");
  } else if (bi_compression == 1024) {
    c.bits = 12;
    info.storage = "12-bit packed (P12L), most significant bit first";
  } else {
    f.fail("biCompression", "biCompression " + std::to_string(bi_compression) +
                                ": only 0 (uncompressed), 256 (10-bit packed) and 1024 (12-bit "
                                "packed) are read");
  }
  c.bottom_up = height > 0;
  info.width_px = width;
  info.height_px = std::abs(height);
  info.frame_count = static_cast<int>(count);
  info.bit_depth = c.bits;
  info.storage += c.bottom_up ? ", rows bottom-up" : ", rows top-down";
  info.fields = {
      {"Version", std::to_string(f.u16(6, "Version"))},
      {"FirstImageNo", std::to_string(first_image_no)},
      {"TotalImageCount", std::to_string(f.u32(12, "TotalImageCount"))},
      {"biBitCount", std::to_string(bit_count)},
      {"biCompression", std::to_string(bi_compression)},
      {"TriggerTime (s since 1970)",
       format_number(f.u32(40, "TriggerTime") + f.u32(36, "TriggerTime") / 4294967296.0)}};

  // SETUP: only behind its marker, and only the fields its Length covers.
  std::uint32_t rate = 0;
  const bool setup_found =
      off_setup + kSetupLength + 2 <= f.size() &&
      f.bytes(off_setup + kSetupMark, 2, "SETUP Mark") == std::vector<unsigned char>{'S', 'T'};
  if (setup_found) {
    const std::uint16_t length = f.u16(off_setup + kSetupLength, "SETUP Length");
    auto covered = [&](std::uint64_t at) {
      return at + 4 <= length && off_setup + at + 4 <= f.size();
    };
    if (covered(kFrameRate)) rate = f.u32(off_setup + kFrameRate, "SETUP FrameRate");
    if (rate == 0) rate = f.u16(off_setup + kFrameRate16, "SETUP FrameRate16");
    if (covered(kShutter_us)) {
      const std::uint32_t shutter = f.u32(off_setup + kShutter_us, "SETUP Shutter");
      if (shutter > 0) info.exposure_s = shutter * 1e-6;
    }
    if (covered(kRealBpp)) {
      const std::uint32_t real = f.u32(off_setup + kRealBpp, "SETUP RealBPP");
      if (real >= 1 && static_cast<int>(real) <= c.bits) info.bit_depth = static_cast<int>(real);
    }
    info.fields.emplace_back("SETUP Length", std::to_string(length));
  }
  if (rate > 0) {
    info.frame_rate_Hz = rate;
    info.frame_time_s = times_at_rate(info.frame_count, rate, 0.0, first_image_no);
    info.time_origin = "trigger";
  } else {
    info.warnings.push_back(f.name() +
                            (setup_found ? ": CINE SETUP gives no frame rate"
                                         : ": CINE SETUP marker \"ST\" not found") +
                            ": no frame times; give --frame-rate-Hz or --frame-times");
  }
  return c;
}

// The pixels' offset of image k, its annotation block and image size checked.
std::uint64_t image_pixels(BinaryFile& f, const Cine& c, int k) {
  const std::string image = "image " + std::to_string(k);
  const std::uint64_t p = f.u64(c.offsets_at + 8ull * k, image + " offset");
  const std::uint32_t annotation =
      f.u32(p, image + " AnnotationSize (at " + std::to_string(p) + ")");
  if (annotation < 8)
    f.fail(image + " AnnotationSize", std::to_string(annotation) + " bytes, less than 8");
  const std::uint32_t size = f.u32(p + annotation - 4, image + " ImageSize");
  const std::uint64_t need = frame_bytes(c.info.width_px, c.info.height_px, c.bits);
  if (size < need)
    f.fail(image + " ImageSize",
           std::to_string(size) + " bytes, the image needs " + std::to_string(need));
  f.require_inside(p + annotation, need, image + " pixels");
  return p + annotation;
}

}  // namespace

ContainerInfo cine_info(const fs::path& path) {
  BinaryFile f(path, "CINE");
  const Cine c = read_cine(f);
  for (int k = 0; k < c.info.frame_count; ++k) image_pixels(f, c, k);
  return c.info;
}

cv::Mat cine_frame(const fs::path& path, int index) {
  BinaryFile f(path, "CINE");
  const Cine c = read_cine(f);
  if (index < 0 || index >= c.info.frame_count)
    f.fail("ImageCount", "no image " + std::to_string(index) + " (the file holds " +
                             std::to_string(c.info.frame_count) + ")");
  const std::uint64_t at = image_pixels(f, c, index);
  return unpack_frame(f.bytes(at, frame_bytes(c.info.width_px, c.info.height_px, c.bits), "pixels"),
                      c.info.width_px, c.info.height_px, c.bits, c.bottom_up);
}

}  // namespace kolsky::dic::detail
