// Kirana .SVF by the layout a public reader (C, from a plasma-physics group recording with a
// Kirana) uses; docs/dic.md gives the table. All fields little-endian:
//   0  signature "FVS\0"            4  u32 header size      8  u32 version
//   12 u32 setup-XML size            16 u64 setup-XML offset
//   24 u32 metadata size             28 u64 metadata offset
//   36 u32 image-info size           40 u64 image-info offset
//   48 u32 image-sequence size       52 u64 image-sequence offset            (60 bytes)
// image info: +0 u32 frame count, +4 u32 width, +8 u32 height, +12 u16 (not identified),
//   +14 u16 bytes per pixel, +16 u16 compression type;
// image sequence: per frame u32 size, u32 offset; a frame is width x height little-endian
//   uint16 pixels, row by row, at its own offset.
#include <cmath>
#include <fstream>

#include "binary_file.h"
#include "camera_formats.h"
#include "xml_fields.h"

namespace kolsky::dic::detail {

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kHeaderBytes = 60;
constexpr std::uint64_t kImageInfoBytes = 18;

struct Layout {
  std::uint64_t image_info_offset = 0, sequence_offset = 0;
  int width = 0, height = 0, frames = 0;
};

struct Block {
  std::uint32_t size;
  std::uint64_t offset;
};

Block block(BinaryFile& f, std::uint64_t at, const std::string& name) {
  Block b{f.u32(at, name + " size"), f.u64(at + 4, name + " offset")};
  f.require_inside(b.offset, b.size,
                   name + " block (offset " + std::to_string(b.offset) + ", size " +
                       std::to_string(b.size) + ")");
  return b;
}

Layout read_layout(BinaryFile& f, ContainerInfo* info) {
  f.require_inside(0, kHeaderBytes, "header");
  const std::uint32_t header_size = f.u32(4, "header size");
  const std::uint32_t version = f.u32(8, "version");
  const Block setup = block(f, 12, "setup-XML");
  const Block meta = block(f, 24, "metadata");
  const Block image_info = block(f, 36, "image-info");
  const Block sequence = block(f, 48, "image-sequence");
  if (image_info.size < kImageInfoBytes) {
    f.fail("image-info size", std::to_string(image_info.size) + " bytes, less than the " +
                                  std::to_string(kImageInfoBytes) + " of its fields");
  }
  const std::uint64_t ii = image_info.offset;
  const std::uint32_t frames = f.u32(ii, "frame count");
  const std::uint32_t width = f.u32(ii + 4, "width");
  const std::uint32_t height = f.u32(ii + 8, "height");
  const std::uint16_t unidentified = f.u16(ii + 12, "image-info +12");
  const std::uint16_t bytes_per_pixel = f.u16(ii + 14, "bytes per pixel");
  const std::uint16_t compression = f.u16(ii + 16, "compression type");
  if (frames == 0 || frames > (1u << 24)) f.fail("frame count", std::to_string(frames) + " frames");
  if (width == 0 || height == 0 || width > 65536 || height > 65536) {
    f.fail("width", "frame size " + std::to_string(width) + " x " + std::to_string(height) + " px");
  }
  if (compression != 0) {
    f.fail("compression type", "compression type " + std::to_string(compression) +
                                   ": compressed frames are not read (only type 0, uncompressed)");
  }
  if (bytes_per_pixel != 2) {
    f.fail("bytes per pixel", std::to_string(bytes_per_pixel) + " bytes per pixel" +
                                  (bytes_per_pixel == 1 ? " (8-bit frames)" : "") +
                                  ": only 2 (16-bit little-endian pixels) is read");
  }
  if (sequence.size < 8ull * frames) {
    f.fail("image-sequence size", std::to_string(sequence.size) + " bytes for the table of " +
                                      std::to_string(frames) + " frames (8 bytes each)");
  }
  if (info) {
    info->fields = {
        {"signature", "FVS"},
        {"header size", std::to_string(header_size)},
        {"version", std::to_string(version)},
        {"setup-XML", std::to_string(setup.size) + " bytes at " + std::to_string(setup.offset)},
        {"metadata", std::to_string(meta.size) + " bytes at " + std::to_string(meta.offset) +
                         " (not interpreted)"},
        {"image-info +12 (not identified)", std::to_string(unidentified)},
        {"bytes per pixel", std::to_string(bytes_per_pixel)},
        {"compression type", std::to_string(compression)}};
  }
  return Layout{ii, sequence.offset, static_cast<int>(width), static_cast<int>(height),
                static_cast<int>(frames)};
}

// Frame k's pixel offset, checked against the file; a frame entry larger than the pixels is
// accepted (the pixels come first), a smaller one refused.
std::uint64_t frame_offset(BinaryFile& f, const Layout& l, int k) {
  const std::string entry = "image-sequence entry " + std::to_string(k);
  const std::uint32_t size = f.u32(l.sequence_offset + 8ull * k, entry + " (frame size)");
  const std::uint32_t offset = f.u32(l.sequence_offset + 8ull * k + 4, entry + " (frame offset)");
  const std::uint64_t need = frame_bytes(l.width, l.height, 16);
  if (size < need) {
    f.fail(entry + " (frame size)", std::to_string(size) + " bytes, a " + std::to_string(l.width) +
                                        " x " + std::to_string(l.height) +
                                        " frame of 16-bit pixels needs " + std::to_string(need));
  }
  f.require_inside(offset, need, entry + " (frame offset " + std::to_string(offset) + ")");
  return offset;
}

void read_setup_xml(BinaryFile& f, ContainerInfo& info) {
  const std::uint32_t size = f.u32(12, "setup-XML size");
  const std::uint64_t offset = f.u64(16, "setup-XML offset");
  if (size == 0) {
    info.warnings.push_back(f.name() + ": SVF has no setup XML: no frame rate, exposure or timing");
    return;
  }
  const auto raw = f.bytes(offset, size, "setup-XML block");
  std::string text(raw.begin(), raw.end());
  while (!text.empty() && text.back() == '\0') text.pop_back();
  std::vector<XmlElement> xml;
  try {
    xml = parse_xml_elements(text, f.name(), "setup XML");
  } catch (const std::exception& e) {
    info.warnings.push_back(std::string(e.what()) + " (no frame rate, exposure or timing taken)");
    return;
  }
  auto first = [&](std::initializer_list<const char*> keys) -> const XmlElement* {
    for (const char* k : keys)
      if (const XmlElement* e = find_element(xml, k)) return e;
    return nullptr;
  };
  // Rate: a bare number is in Hz (frames per second); an interval needs its unit.
  if (const XmlElement* e = first({"FrameRate", "FPS", "FramesPerSecond", "RecordRate"})) {
    if (const auto n = number_with_unit(*e)) {
      const auto hz = hertz(n->first, n->second.empty() ? "hz" : n->second);
      if (hz && *hz > 0) info.frame_rate_Hz = *hz;
      info.fields.emplace_back("setup XML " + e->path, e->text);
    }
  }
  // Significant bits (a Kirana records 10 bits in each 16-bit pixel), when the XML says.
  if (const XmlElement* e = first({"BitDepth", "BitsPerPixel"})) {
    const auto n = number_with_unit(*e);
    if (n && n->first >= 1 && n->first <= 16 && n->second.empty())
      info.bit_depth = static_cast<int>(n->first);
    info.fields.emplace_back("setup XML " + e->path, e->text);
  }
  auto time_of = [&](const XmlElement* e, const char* what) -> std::optional<double> {
    if (!e) return std::nullopt;
    info.fields.emplace_back("setup XML " + e->path, e->text);
    const auto n = number_with_unit(*e);
    if (!n) return std::nullopt;
    if (const auto s = seconds(n->first, n->second)) return s;
    info.warnings.push_back(f.name() + ": setup XML " + e->path + " = '" + e->text + "': " +
                            (n->second.empty() ? "no unit" : "unknown unit '" + n->second + "'") +
                            ", so the " + what + " is not used");
    return std::nullopt;
  };
  if (!info.frame_rate_Hz) {
    if (const auto dt =
            time_of(first({"InterframeTime", "FrameInterval", "FramePeriod"}), "frame interval");
        dt && *dt > 0)
      info.frame_rate_Hz = 1.0 / *dt;
  }
  info.exposure_s =
      time_of(first({"Exposure", "ExposureTime", "Shutter", "IntegrationTime"}), "exposure");
  const auto delay = time_of(first({"TriggerDelay", "FirstFrameTime", "Delay"}), "trigger delay");
  if (info.frame_rate_Hz) {
    info.frame_time_s = times_at_rate(info.frame_count, *info.frame_rate_Hz, delay.value_or(0), 0);
    info.time_origin = delay ? "trigger" : "first frame";
  } else {
    info.warnings.push_back(f.name() +
                            ": SVF setup XML gives no frame rate: give --frame-rate-Hz or "
                            "--frame-times");
  }
}

}  // namespace

bool has_svf_signature(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char s[4] = {};
  in.read(s, 4);
  return in && s[0] == 'F' && s[1] == 'V' && s[2] == 'S' && s[3] == '\0';
}

ContainerInfo svf_info(const fs::path& path) {
  if (!has_svf_signature(path)) return svf_guessed_info(path);
  BinaryFile f(path, "SVF");
  ContainerInfo info;
  info.format = "Kirana SVF";
  info.pixel_file = path;
  const Layout l = read_layout(f, &info);
  info.width_px = l.width;
  info.height_px = l.height;
  info.frame_count = l.frames;
  info.bit_depth = 16;
  info.storage = "16-bit little-endian, row by row, each frame at its own offset";
  for (int k = 0; k < l.frames; ++k) frame_offset(f, l, k);
  read_setup_xml(f, info);
  return info;
}

cv::Mat svf_frame(const fs::path& path, int index) {
  if (!has_svf_signature(path)) return svf_guessed_frame(path, index);
  BinaryFile f(path, "SVF");
  const Layout l = read_layout(f, nullptr);
  if (index < 0 || index >= l.frames) {
    f.fail("frame count", "no frame " + std::to_string(index) + " (the file holds " +
                              std::to_string(l.frames) + ")");
  }
  const std::uint64_t at = frame_offset(f, l, index);
  return unpack_frame(f.bytes(at, frame_bytes(l.width, l.height, 16), "frame pixels"), l.width,
                      l.height, 16);
}

}  // namespace kolsky::dic::detail
