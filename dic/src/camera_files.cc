#include "kolsky/dic/camera_files.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "camera_formats.h"

namespace kolsky::dic {

namespace fs = std::filesystem;

namespace {
std::string extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}
}  // namespace

bool is_camera_container(const fs::path& path) {
  const std::string e = extension(path);
  return e == ".svf" || e == ".mraw" || e == ".cih" || e == ".cihx" || e == ".cine";
}

ContainerInfo read_container_info(const fs::path& path) {
  const std::string e = extension(path);
  if (e == ".svf") return detail::svf_info(path);
  if (e == ".cine") return detail::cine_info(path);
  return detail::mraw_info(path);
}

cv::Mat read_container_frame(const fs::path& path, int index, std::vector<std::string>* warnings) {
  if (warnings) {
    const ContainerInfo info = read_container_info(path);
    warnings->insert(warnings->end(), info.warnings.begin(), info.warnings.end());
  }
  const std::string e = extension(path);
  if (e == ".svf") return detail::svf_frame(path, index);
  if (e == ".cine") return detail::cine_frame(path, index);
  return detail::mraw_frame(path, index);
}

namespace detail {

std::vector<double> times_at_rate(int count, double rate_Hz, double first_s, long first_number) {
  std::vector<double> t(static_cast<std::size_t>(std::max(count, 0)));
  for (int k = 0; k < count; ++k)
    t[static_cast<std::size_t>(k)] = first_s + static_cast<double>(first_number + k) / rate_Hz;
  return t;
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

}  // namespace detail
}  // namespace kolsky::dic
