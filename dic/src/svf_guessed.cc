// The SVF layout Kolsky guessed before the published one was found (issue 28), kept only for
// files without the "FVS\0" signature that hold such a block, and always with a warning: a
// binary header of unknown content, an XML block (<?xml ... ?> to the end of its root element)
// giving <Width>, <Height>, <NumberOfFrames> (or FrameCount, Frames) and optionally
// <FrameRate> (Hz) and <BitDepth>, then the frames as little-endian uint16, row-major, packed
// contiguously at the end of the file.
#include <algorithm>
#include <fstream>
#include <regex>

#include "binary_file.h"
#include "camera_formats.h"
#include "kolsky/data/error.h"

namespace kolsky::dic::detail {

namespace fs = std::filesystem;
using data::InputError;

namespace {

struct Guessed {
  ContainerInfo info;
  std::uint64_t data_offset = 0;
};

std::string xml_value(const std::string& xml, const std::vector<std::string>& tags) {
  for (const auto& tag : tags) {
    const std::regex re("<" + tag + "(\\s[^>]*)?>\\s*([^<]*?)\\s*</" + tag + ">",
                        std::regex::icase);
    std::smatch m;
    if (std::regex_search(xml, m, re)) return m[2].str();
  }
  return {};
}

Guessed read_guessed(const fs::path& path) {
  BinaryFile f(path, "SVF");
  const std::string name = path.string();
  const std::uint64_t size = f.size();
  const auto raw = f.bytes(0, std::min<std::uint64_t>(size, 1 << 20), "header");
  const std::string head(raw.begin(), raw.end());
  const auto start = head.find("<?xml");
  if (start == std::string::npos) {
    f.fail("signature",
           "neither the published layout (signature \"FVS\\0\" at offset 0) nor an XML setup "
           "block: not an SVF file");
  }
  const std::regex root("<([A-Za-z_][\\w.-]*)[\\s>]");
  std::smatch m;
  const auto decl_end = head.find("?>", start);
  const std::string after = decl_end == std::string::npos ? "" : head.substr(decl_end + 2);
  if (!std::regex_search(after, m, root)) throw InputError(name, 0, "", "SVF: empty XML block");
  const std::string close = "</" + m[1].str() + ">";
  const auto end = head.find(close, start);
  if (end == std::string::npos) throw InputError(name, 0, "", "SVF: unterminated XML block");
  const std::string xml = head.substr(start, end + close.size() - start);
  auto integer = [&](const std::vector<std::string>& tags, bool required, int fallback) {
    const std::string v = xml_value(xml, tags);
    if (v.empty()) {
      if (required) throw InputError(name, 0, tags.front(), "SVF: missing in the XML block");
      return fallback;
    }
    try {
      return std::stoi(v);
    } catch (const std::exception&) {
      throw InputError(name, 0, tags.front(), "SVF: not an integer: '" + v + "'");
    }
  };
  Guessed g;
  ContainerInfo& info = g.info;
  info.format = "SVF (guessed layout)";
  info.pixel_file = path;
  info.width_px = integer({"Width", "ImageWidth"}, true, 0);
  info.height_px = integer({"Height", "ImageHeight"}, true, 0);
  info.frame_count = integer({"NumberOfFrames", "FrameCount", "Frames"}, true, 0);
  info.bit_depth = integer({"BitDepth", "BitsPerPixel"}, false, 16);
  info.storage = "16-bit little-endian, packed at the end of the file (guessed)";
  const std::string rate = xml_value(xml, {"FrameRate", "FPS"});
  if (!rate.empty() && std::atof(rate.c_str()) > 0) {
    info.frame_rate_Hz = std::atof(rate.c_str());
    info.frame_time_s = times_at_rate(info.frame_count, *info.frame_rate_Hz, 0.0, 0);
    info.time_origin = "first frame";
  }
  if (info.width_px <= 0 || info.height_px <= 0 || info.frame_count <= 0) {
    throw InputError(name, 0, "", "SVF: non-positive width, height or frame count");
  }
  const std::uint64_t data = frame_bytes(info.width_px, info.height_px, 16) * info.frame_count;
  const std::uint64_t xml_end = end + close.size();
  if (size < xml_end + data) {
    throw InputError(name, 0, "",
                     "SVF: file too short for " + std::to_string(info.frame_count) + " frames of " +
                         std::to_string(info.width_px) + "x" + std::to_string(info.height_px));
  }
  g.data_offset = size - data;
  info.warnings.push_back(name +
                          ": SVF without the published signature \"FVS\\0\": read by the layout "
                          "guessed before issue 28 (XML block, frames packed at the end of the "
                          "file); check the frames");
  return g;
}

}  // namespace

ContainerInfo svf_guessed_info(const fs::path& path) { return read_guessed(path).info; }

cv::Mat svf_guessed_frame(const fs::path& path, int index) {
  const Guessed g = read_guessed(path);
  if (index < 0 || index >= g.info.frame_count)
    throw InputError(path.string(), 0, "", "SVF: no frame " + std::to_string(index));
  BinaryFile f(path, "SVF");
  const std::uint64_t bytes = frame_bytes(g.info.width_px, g.info.height_px, 16);
  return unpack_frame(f.bytes(g.data_offset + bytes * index, bytes, "frame pixels"),
                      g.info.width_px, g.info.height_px, 16);
}

}  // namespace kolsky::dic::detail
