// Photron recordings: the pixels in a .mraw file, described by a .cih (text lines
// "Key : Value") or a .cihx (XML inside a <cih> element) of the same name. The fields used,
// in the .cih's words: Image Width, Image Height, Total Frame, Color Type (Mono only), Color
// Bit (8, 10, 12, 16), Record Rate(fps), Start Frame, Shutter Speed(s), File Format (MRaw),
// EffectiveBit Depth / Side. Frames follow one another from byte 0: 8-bit one byte a pixel,
// 10- and 12-bit packed most significant bit first (12-bit: two pixels in three bytes),
// 16-bit little-endian.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

#include "binary_file.h"
#include "camera_formats.h"
#include "kolsky/data/error.h"
#include "xml_fields.h"

namespace kolsky::dic::detail {

namespace fs = std::filesystem;
using data::InputError;

namespace {

struct Cih {
  fs::path file;
  std::map<std::string, std::pair<std::string, int>> values;  // key -> (value, line; 0 in XML)
  std::vector<std::pair<std::string, std::string>> order;     // as written, for the listing
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// The file beside `p` with the first of `extensions` (tried as written and in capitals) that
// exists; empty when none does.
fs::path with_extension(const fs::path& p, std::initializer_list<const char*> extensions) {
  for (const char* e : extensions) {
    std::string upper = e;
    std::transform(upper.begin(), upper.end(), upper.begin(),
                   [](unsigned char c) { return std::toupper(c); });
    for (const std::string& ext : {std::string(e), upper}) {
      fs::path q = p;
      q.replace_extension(ext);
      std::error_code ec;
      if (fs::exists(q, ec)) return q;
    }
  }
  return {};
}

Cih read_cih_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), 0, "", "CIH: cannot open");
  Cih c{file, {}, {}};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line) == "END") break;
    const auto colon = line.find(" : ");
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 3));
    c.values.emplace(key, std::make_pair(value, number));
    c.order.emplace_back(key, value);
  }
  return c;
}

// The .cihx's elements under their .cih names (the layout pyMRAW and Photron's PFV use).
Cih read_cihx(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto b = all.find("<cih>"), e = all.rfind("</cih>");
  if (b == std::string::npos || e == std::string::npos || e < b)
    throw InputError(file.string(), 0, "cih", "CIHX: no <cih> ... </cih> element");
  const auto xml = parse_xml_elements(all.substr(b, e + 6 - b), file.string(), "cih");
  static const std::pair<const char*, const char*> kNames[] = {
      {"cih/imageDataInfo/resolution/width", "Image Width"},
      {"cih/imageDataInfo/resolution/height", "Image Height"},
      {"cih/frameInfo/totalFrame", "Total Frame"},
      {"cih/frameInfo/startFrame", "Start Frame"},
      {"cih/recordInfo/recordRate", "Record Rate(fps)"},
      {"cih/recordInfo/shutterSpeed", "Shutter Speed(s)"},
      {"cih/imageDataInfo/colorInfo/type", "Color Type"},
      {"cih/imageDataInfo/colorInfo/bit", "Color Bit"},
      {"cih/imageDataInfo/effectiveBit/depth", "EffectiveBit Depth"},
      {"cih/imageDataInfo/effectiveBit/side", "EffectiveBit Side"},
      {"cih/imageFileInfo/fileFormat", "File Format"},
  };
  Cih c{file, {}, {}};
  for (const auto& [path, key] : kNames) {
    if (const XmlElement* el = find_element(xml, path)) {
      c.values.emplace(key, std::make_pair(el->text, 0));
      c.order.emplace_back(std::string(key) + " (" + el->path + ")", el->text);
    }
  }
  return c;
}

struct Recording {
  ContainerInfo info;
  int bits = 0;
};

Recording read_recording(const fs::path& path) {
  const std::string e = lower(path.extension().string());
  fs::path header = path, pixels = path;
  if (e == ".mraw") {
    header = with_extension(path, {".cihx", ".cih"});
    if (header.empty())
      throw InputError(path.string(), 0, "",
                       "MRAW: no .cih or .cihx beside it (the header giving size and depth)");
  } else {
    pixels = with_extension(path, {".mraw"});
    if (pixels.empty())
      throw InputError(path.string(), 0, "", "CIH: no .mraw beside it (the pixels)");
  }
  std::error_code ec;
  if (!fs::is_regular_file(header, ec)) throw InputError(header.string(), 0, "", "no such file");
  const Cih cih =
      lower(header.extension().string()) == ".cihx" ? read_cihx(header) : read_cih_text(header);
  const std::string name = header.string();
  auto text = [&](const char* key) -> const std::pair<std::string, int>* {
    const auto it = cih.values.find(key);
    return it == cih.values.end() ? nullptr : &it->second;
  };
  auto integer = [&](const char* key, bool required, long fallback) -> long {
    const auto* v = text(key);
    if (!v) {
      if (required) throw InputError(name, 0, key, "CIH: missing");
      return fallback;
    }
    std::size_t used = 0;
    long n = 0;
    try {
      n = std::stol(v->first, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->first.size())
      throw InputError(name, v->second, key, "CIH: not an integer: '" + v->first + "'");
    return n;
  };
  Recording r;
  ContainerInfo& info = r.info;
  info.format = lower(header.extension().string()) == ".cihx" ? "Photron MRAW (.cihx)"
                                                              : "Photron MRAW (.cih)";
  info.pixel_file = pixels;
  info.fields = cih.order;
  if (const auto* f = text("File Format"); f && lower(f->first) != "mraw") {
    throw InputError(name, f->second, "File Format",
                     "CIH: File Format '" + f->first + "': only MRaw recordings are read here " +
                         "(TIFF, BMP, ... frames are read as image files)");
  }
  if (const auto* t = text("Color Type"); t && lower(t->first) != "mono") {
    throw InputError(
        name, t->second, "Color Type",
        "CIH: Color Type '" + t->first + "': colour recordings are not read (monochrome only)");
  }
  const long width = integer("Image Width", true, 0), height = integer("Image Height", true, 0);
  const long frames = integer("Total Frame", true, 0);
  r.bits = static_cast<int>(integer("Color Bit", true, 0));
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
    throw InputError(name, 0, "Image Width",
                     "CIH: frame size " + std::to_string(width) + " x " + std::to_string(height));
  if (frames <= 0 || frames > (1L << 26))
    throw InputError(name, 0, "Total Frame", "CIH: " + std::to_string(frames) + " frames");
  if (r.bits == 24 || r.bits == 36 || r.bits == 48)
    throw InputError(name, 0, "Color Bit",
                     "CIH: Color Bit " + std::to_string(r.bits) +
                         ": a colour recording, not read (monochrome only)");
  if (r.bits != 8 && r.bits != 10 && r.bits != 12 && r.bits != 16)
    throw InputError(name, 0, "Color Bit",
                     "CIH: Color Bit " + std::to_string(r.bits) + ": only 8, 10, 12, 16 are read");
  info.width_px = static_cast<int>(width);
  info.height_px = static_cast<int>(height);
  info.frame_count = static_cast<int>(frames);
  const long effective = integer("EffectiveBit Depth", false, r.bits);
  info.bit_depth = effective > 0 && effective <= r.bits ? static_cast<int>(effective) : r.bits;
  info.storage = r.bits == 8 ? "8-bit"
                 : r.bits == 16
                     ? "16-bit little-endian"
                     : std::to_string(r.bits) + "-bit packed, most significant bit first";
  if (const auto* side = text("EffectiveBit Side"); side && info.bit_depth < r.bits)
    info.storage += ", significant bits on the " + lower(side->first) + " side";

  if (const auto* rate = text("Record Rate(fps)")) {
    const double v = std::atof(rate->first.c_str());
    if (!(v > 0))
      throw InputError(name, rate->second, "Record Rate(fps)",
                       "CIH: not a positive rate: '" + rate->first + "'");
    info.frame_rate_Hz = v;
    const bool has_start = text("Start Frame") != nullptr;
    info.frame_time_s = times_at_rate(info.frame_count, v, 0.0, integer("Start Frame", false, 0));
    info.time_origin = has_start ? "trigger" : "first frame";
  } else {
    info.warnings.push_back(name + ": CIH gives no Record Rate(fps): give --frame-rate-Hz");
  }
  if (const auto* s = text("Shutter Speed(s)")) {
    XmlElement as_element;
    as_element.text = s->first;
    if (const auto n = number_with_unit(as_element); n && n->first > 0) info.exposure_s = n->first;
  }
  BinaryFile f(pixels, "MRAW");
  const std::uint64_t need = frame_bytes(info.width_px, info.height_px, r.bits) * frames;
  if (f.size() < need) {
    throw InputError(pixels.string(), 0, "Total Frame",
                     "MRAW: " + std::to_string(frames) + " frames of " + std::to_string(width) +
                         " x " + std::to_string(height) + " at " + std::to_string(r.bits) +
                         " bits need " + std::to_string(need) + " bytes, the file holds " +
                         std::to_string(f.size()) + ": truncated, or the header does not match");
  }
  if (f.size() > need)
    info.warnings.push_back(pixels.string() + ": MRAW holds " + std::to_string(f.size() - need) +
                            " bytes more than the " + std::to_string(frames) +
                            " frames of its header (ignored)");
  if ((static_cast<std::uint64_t>(width) * height * r.bits) % 8 != 0)
    throw InputError(name, 0, "Image Width", "CIH: a frame does not end on a byte boundary");
  return r;
}

}  // namespace

ContainerInfo mraw_info(const fs::path& path) { return read_recording(path).info; }

cv::Mat mraw_frame(const fs::path& path, int index) {
  const Recording r = read_recording(path);
  const ContainerInfo& info = r.info;
  if (index < 0 || index >= info.frame_count)
    throw InputError(path.string(), 0, "Total Frame",
                     "MRAW: no frame " + std::to_string(index) + " (the recording holds " +
                         std::to_string(info.frame_count) + ")");
  BinaryFile f(info.pixel_file, "MRAW");
  const std::uint64_t bytes = frame_bytes(info.width_px, info.height_px, r.bits);
  return unpack_frame(f.bytes(bytes * index, bytes, "frame " + std::to_string(index)),
                      info.width_px, info.height_px, r.bits);
}

}  // namespace kolsky::dic::detail
