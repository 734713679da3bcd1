#include "kolsky/dic/images.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::dic {

namespace fs = std::filesystem;
using data::InputError;

std::string FrameSource::name() const {
  return page == 0 ? path.string() : path.string() + "[" + std::to_string(page) + "]";
}

namespace {

bool is_svf(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".svf";
}

void require_file(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(p.string(), 0, "", "no such file");
  if (!fs::is_regular_file(p, ec)) throw InputError(p.string(), 0, "", "not a regular file");
  if (fs::file_size(p, ec) == 0) throw InputError(p.string(), 0, "", "empty file");
}

cv::Mat to_grey(cv::Mat image, const std::string& name, std::vector<std::string>* warnings) {
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw InputError(name, 0, "", "unsupported pixel type (need 8- or 16-bit integers)");
  }
  if (image.channels() == 1) return image;
  if (warnings) {
    warnings->push_back(name + ": colour image (" + std::to_string(image.channels()) +
                        " channels) converted to grey");
  }
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

std::string xml_value(const std::string& xml, const std::vector<std::string>& tags) {
  for (const auto& tag : tags) {
    const std::regex re("<" + tag + "(\\s[^>]*)?>\\s*([^<]*?)\\s*</" + tag + ">",
                        std::regex::icase);
    std::smatch m;
    if (std::regex_search(xml, m, re)) return m[2].str();
  }
  return {};
}

// A JPEG file ends with its EOI marker: walks the marker segments from SOI (APPn segments by
// their length, so an EXIF thumbnail's own EOI is skipped) and each scan's entropy-coded data
// up to the next marker. libjpeg only warns ("Premature end of JPEG file") and fills the rest
// of a truncated image grey; the reader refuses it instead. Returns an empty string when whole.
std::string jpeg_truncation(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto at = [&](std::size_t i) { return static_cast<unsigned char>(b[i]); };
  if (b.size() < 4 || at(0) != 0xFF || at(1) != 0xD8) return {};  // not a JPEG
  std::size_t i = 2;
  while (i + 1 < b.size()) {
    if (at(i) != 0xFF) return "bytes where a marker should start at offset " + std::to_string(i);
    while (i < b.size() && at(i) == 0xFF) ++i;  // fill bytes
    if (i >= b.size()) break;
    const unsigned char m = at(i++);
    if (m == 0xD9) return {};
    if ((m >= 0xD0 && m <= 0xD7) || m == 0x01) continue;
    if (i + 1 >= b.size()) break;
    const std::size_t length = static_cast<std::size_t>(at(i)) << 8 | at(i + 1);
    i += length;
    if (m == 0xDA) {  // a scan: entropy-coded data until a marker other than RSTn or a stuffed 0
      while (i + 1 < b.size() &&
             !(at(i) == 0xFF && at(i + 1) != 0x00 && !(at(i + 1) >= 0xD0 && at(i + 1) <= 0xD7)))
        ++i;
    }
  }
  return "the file ends before the JPEG end-of-image marker (" + std::to_string(b.size()) +
         " bytes): truncated";
}
}  // namespace

int frame_count(const fs::path& path) {
  if (is_svf(path)) return read_svf_info(path).frames;
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  if (e == ".tif" || e == ".tiff") {
    require_file(path);
    const std::size_t n = cv::imcount(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    if (n == 0) throw InputError(path.string(), 0, "", "unreadable TIFF");
    return static_cast<int>(n);
  }
  return 1;
}

cv::Mat read_frame(const FrameSource& source, std::vector<std::string>* warnings) {
  const std::string name = source.path.string();
  require_file(source.path);
  if (is_svf(source.path)) return read_svf_frame(source.path, source.page);
  if (const std::string why = jpeg_truncation(source.path); !why.empty())
    throw InputError(name, 0, "", "unreadable JPEG frame: " + why);
  const int flags = cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR;
  cv::Mat image;
  try {
    if (source.page == 0) {
      image = cv::imread(name, flags);
    } else {
      std::vector<cv::Mat> pages;
      cv::imreadmulti(name, pages, source.page, 1, flags);
      if (!pages.empty()) image = pages.front();
    }
  } catch (const cv::Exception& e) {
    throw InputError(name, 0, "", std::string("unreadable image: ") + e.what());
  }
  if (image.empty()) {
    throw InputError(name, 0, "",
                     source.page == 0 ? "unreadable image (corrupt or unsupported format)"
                                      : "no page " + std::to_string(source.page));
  }
  return to_grey(image, source.name(), warnings);
}

std::vector<FrameSource> sequence_from_list(const std::vector<fs::path>& files) {
  std::vector<FrameSource> out;
  for (const auto& f : files) {
    require_file(f);
    const int n = frame_count(f);
    for (int p = 0; p < n; ++p) out.push_back(FrameSource{f, p});
  }
  return out;
}

std::vector<FrameSource> sequence_from_glob(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string name = p.filename().string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(pattern, 0, "", "no such directory");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && fnmatch(name.c_str(), entry.path().filename().c_str(), 0) == 0) {
      files.push_back(entry.path());
    }
  }
  if (files.empty()) throw InputError(pattern, 0, "", "no file matches");
  std::sort(files.begin(), files.end());
  return sequence_from_list(files);
}

std::vector<FrameSource> sequence_from_pattern(const std::string& pattern, int first, int count) {
  auto format = [&](int i) {
    std::vector<char> buffer(pattern.size() + 64);
    std::snprintf(buffer.data(), buffer.size(), pattern.c_str(), i);
    return std::string(buffer.data());
  };
  std::vector<fs::path> files;
  for (int i = first; count < 0 || i < first + count; ++i) {
    const fs::path f = format(i);
    std::error_code ec;
    if (!fs::exists(f, ec)) {
      if (count >= 0) throw InputError(f.string(), 0, "", "missing frame in the sequence");
      break;
    }
    files.push_back(f);
  }
  if (files.empty()) throw InputError(format(first), 0, "", "no such file (first frame)");
  return sequence_from_list(files);
}

std::vector<FrameSource> expand_sequence(const std::vector<std::string>& entries) {
  static const std::regex printf_field("%0?[0-9]*d");
  std::vector<FrameSource> out;
  for (const auto& e : entries) {
    std::vector<FrameSource> part;
    if (e.find_first_of("*?") != std::string::npos) {
      part = sequence_from_glob(e);
    } else if (std::regex_search(e, printf_field)) {
      std::vector<char> buffer(e.size() + 64);
      std::snprintf(buffer.data(), buffer.size(), e.c_str(), 0);
      std::error_code ec;
      part = sequence_from_pattern(e, fs::exists(buffer.data(), ec) ? 0 : 1, -1);
    } else {
      part = sequence_from_list({fs::path(e)});
    }
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

std::vector<double> frame_times_from_rate(int count, double frame_rate_Hz, double first_s) {
  if (!(frame_rate_Hz > 0.0)) throw InputError("frame rate must be > 0 Hz");
  std::vector<double> t(static_cast<std::size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) t[i] = first_s + i / frame_rate_Hz;
  return t;
}

std::vector<double> read_frame_times(const fs::path& file, int count) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "", "cannot open frame-time file");
  std::vector<double> t;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    line = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
    if (t.empty() && line == "time_s") continue;
    std::istringstream s(line);
    double v = 0.0;
    std::string rest;
    if (!(s >> v) || (s >> rest)) {
      throw InputError(file.string(), number, "time_s", "not a number: '" + line + "'");
    }
    t.push_back(v);
  }
  if (static_cast<int>(t.size()) < count) {
    throw InputError(file.string(), 0, "time_s",
                     std::to_string(t.size()) + " times for " + std::to_string(count) + " frames");
  }
  t.resize(static_cast<std::size_t>(count));
  return t;
}

SvfInfo read_svf_info(const fs::path& path) {
  require_file(path);
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name, 0, "", "cannot open");
  const std::uint64_t size = fs::file_size(path);
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 1 << 20)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  const auto start = head.find("<?xml");
  if (start == std::string::npos) throw InputError(name, 0, "", "SVF: no XML setup block");
  const std::regex root("<([A-Za-z_][\\w.-]*)[\\s>]");
  std::smatch m;
  const std::string after = head.substr(head.find("?>", start) + 2);
  if (!std::regex_search(after, m, root)) throw InputError(name, 0, "", "SVF: empty XML block");
  const std::string close = "</" + m[1].str() + ">";
  const auto end = head.find(close, start);
  if (end == std::string::npos) throw InputError(name, 0, "", "SVF: unterminated XML block");
  SvfInfo info;
  info.xml = head.substr(start, end + close.size() - start);
  auto integer = [&](const std::vector<std::string>& tags, bool required, int fallback) {
    const std::string v = xml_value(info.xml, tags);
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
  info.width = integer({"Width", "ImageWidth"}, true, 0);
  info.height = integer({"Height", "ImageHeight"}, true, 0);
  info.frames = integer({"NumberOfFrames", "FrameCount", "Frames"}, true, 0);
  info.bit_depth = integer({"BitDepth", "BitsPerPixel"}, false, 16);
  const std::string rate = xml_value(info.xml, {"FrameRate", "FPS"});
  if (!rate.empty()) info.frame_rate_Hz = std::atof(rate.c_str());
  if (info.width <= 0 || info.height <= 0 || info.frames <= 0) {
    throw InputError(name, 0, "", "SVF: non-positive width, height or frame count");
  }
  const std::uint64_t data = 2ULL * info.width * info.height * info.frames;
  const std::uint64_t xml_end = end + close.size();
  if (size < xml_end + data) {
    throw InputError(name, 0, "",
                     "SVF: file too short for " + std::to_string(info.frames) + " frames of " +
                         std::to_string(info.width) + "x" + std::to_string(info.height));
  }
  info.data_offset = size - data;
  return info;
}

cv::Mat read_svf_frame(const fs::path& path, int index) {
  const SvfInfo info = read_svf_info(path);
  if (index < 0 || index >= info.frames) {
    throw InputError(path.string(), 0, "", "SVF: no frame " + std::to_string(index));
  }
  std::ifstream in(path, std::ios::binary);
  const std::uint64_t bytes = 2ULL * info.width * info.height;
  in.seekg(static_cast<std::streamoff>(info.data_offset + bytes * index));
  std::vector<unsigned char> raw(bytes);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw InputError(path.string(), 0, "", "SVF: short read");
  cv::Mat frame(info.height, info.width, CV_16U);
  for (int r = 0; r < info.height; ++r) {
    auto* row = frame.ptr<std::uint16_t>(r);
    for (int c = 0; c < info.width; ++c) {
      const std::size_t k = 2 * (static_cast<std::size_t>(r) * info.width + c);
      row[c] = static_cast<std::uint16_t>(raw[k] | (raw[k + 1] << 8));
    }
  }
  return frame;
}

void write_svf(const fs::path& path, const std::vector<cv::Mat>& frames, double frame_rate_Hz,
               int bit_depth) {
  if (frames.empty()) throw std::invalid_argument("write_svf: no frames");
  const int w = frames[0].cols, h = frames[0].rows;
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Setup>\n  <Camera>Kirana (assumed layout)"
      << "</Camera>\n  <Width>" << w << "</Width>\n  <Height>" << h << "</Height>\n"
      << "  <NumberOfFrames>" << frames.size() << "</NumberOfFrames>\n  <FrameRate>"
      << frame_rate_Hz << "</FrameRate>\n  <BitDepth>" << bit_depth << "</BitDepth>\n</Setup>\n";
  std::ofstream out(path, std::ios::binary);
  std::string header(64, '\0');
  header.replace(0, 8, "SVF-TEST");
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  const std::string x = xml.str();
  out.write(x.data(), static_cast<std::streamsize>(x.size()));
  for (const auto& f : frames) {
    if (f.type() != CV_16U || f.cols != w || f.rows != h) {
      throw std::invalid_argument("write_svf: frames must be CV_16U of one size");
    }
    for (int r = 0; r < h; ++r) {
      const auto* row = f.ptr<std::uint16_t>(r);
      for (int c = 0; c < w; ++c) {
        const char b[2] = {static_cast<char>(row[c] & 0xff), static_cast<char>(row[c] >> 8)};
        out.write(b, 2);
      }
    }
  }
  if (!out) throw data::InputError(path.string(), 0, "", "cannot write SVF");
}

}  // namespace kolsky::dic
