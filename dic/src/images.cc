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
#include "kolsky/dic/camera_files.h"

namespace kolsky::dic {

namespace fs = std::filesystem;
using data::InputError;

std::string FrameSource::name() const {
  return page == 0 ? path.string() : path.string() + "[" + std::to_string(page) + "]";
}

namespace {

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
  if (is_camera_container(path)) return read_container_info(path).frame_count;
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

std::optional<double> container_frame_time(const FrameSource& source) {
  if (!is_camera_container(source.path)) return std::nullopt;
  const ContainerInfo info = read_container_info(source.path);
  if (source.page < 0 || static_cast<std::size_t>(source.page) >= info.frame_time_s.size())
    return std::nullopt;
  return info.frame_time_s[static_cast<std::size_t>(source.page)];
}

cv::Mat read_frame(const FrameSource& source, std::vector<std::string>* warnings) {
  const std::string name = source.path.string();
  require_file(source.path);
  if (is_camera_container(source.path))
    return read_container_frame(source.path, source.page, warnings);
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

}  // namespace kolsky::dic
