// `kolsky frames FILE [--to DIR]`: what a camera container (or any frame file `kolsky dic`
// reads) holds, and its frames exported as 16-bit TIFF for other tools (docs/dic.md).
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "commands.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/camera_files.h"
#include "kolsky/dic/images.h"
#include "kolsky/pipelines/progress.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

struct FramesArgs {
  std::string file;
  std::string to;
};

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}

// Times listed in full up to this many frames; beyond, the first and last few.
constexpr std::size_t kTimesListed = 12;

void print_times(const std::vector<double>& t, const std::string& origin) {
  std::cout << "  frame times (s, from the " << origin << "):";
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t.size() > kTimesListed && k == kTimesListed / 2) {
      std::cout << " ...";
      k = t.size() - kTimesListed / 2;
    }
    std::cout << " " << number(t[k]);
  }
  std::cout << "\n";
}

// `bytes` to `target` through a temporary in the same directory and a rename, so that `target`
// is either the old file or the whole new one.
void write_atomically(const fs::path& target, const std::vector<unsigned char>& bytes) {
  static int counter = 0;
  const fs::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".tmp-" +
                              std::to_string(::getpid()) + "-" + std::to_string(counter++));
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw data::InputError(target.string(), 0, "", "cannot write (disk full or no permission)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw data::InputError(target.string(), 0, "", "cannot rename the temporary into place");
  }
}

void run(const FramesArgs& a) {
  const fs::path file(a.file);
  const std::vector<dic::FrameSource> frames = dic::sequence_from_list({file});
  std::vector<std::string> warnings;
  std::optional<dic::ContainerInfo> info;
  std::set<fs::path> inputs = {fs::absolute(file)};
  std::cout << "kolsky frames: " << file.string() << "\n";
  if (dic::is_camera_container(file)) {
    info = dic::read_container_info(file);
    inputs.insert(fs::absolute(info->pixel_file));
    std::cout << "  format: " << info->format;
    if (info->pixel_file != file) std::cout << " (pixels in " << info->pixel_file.string() << ")";
    std::cout << "\n  frames: " << info->frame_count << " of " << info->width_px << " x "
              << info->height_px << " px, " << info->bit_depth << " significant bits ("
              << info->storage << ")\n";
    std::cout << "  frame rate: "
              << (info->frame_rate_Hz ? number(*info->frame_rate_Hz) + " Hz" : "not given")
              << "\n  exposure: "
              << (info->exposure_s ? number(*info->exposure_s) + " s" : "not given") << "\n";
    if (info->frame_time_s.empty())
      std::cout << "  frame times: none in the file (give --frame-rate-Hz to kolsky dic)\n";
    else
      print_times(info->frame_time_s, info->time_origin);
    for (const auto& [key, value] : info->fields) std::cout << "  " << key << ": " << value << "\n";
    warnings = info->warnings;
  } else {
    const cv::Mat first = dic::read_frame(frames.front(), &warnings);
    std::cout << "  format: image file (" << file.extension().string()
              << ")\n  frames: " << frames.size() << " of " << first.cols << " x " << first.rows
              << " px, " << (first.depth() == CV_16U ? 16 : 8)
              << "-bit container\n  frame rate, exposure and times: not in the file\n";
  }
  for (const auto& w : warnings) std::cerr << "kolsky frames: warning: " << w << "\n";
  if (a.to.empty()) return;

  const fs::path dir(a.to);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw data::InputError(a.to, 0, "--to", "not a directory");
  const int digits = std::max<int>(4, static_cast<int>(std::to_string(frames.size()).size()));
  auto target_of = [&](std::size_t k) {
    std::ostringstream name;
    name << file.stem().string() << "_" << std::setw(digits) << std::setfill('0') << k << ".tif";
    return dir / name.str();
  };
  const fs::path times_file = dir / (file.stem().string() + "_times.txt");
  // Never overwrite an input, whatever the names.
  auto check_not_input = [&](const fs::path& target) {
    for (const auto& in : inputs) {
      if (fs::exists(target, ec) && fs::equivalent(target, in, ec)) {
        throw data::InputError(
            target.string(), 0, "--to",
            "would overwrite the input " + in.string() + "; choose another directory");
      }
    }
  };
  for (std::size_t k = 0; k < frames.size(); ++k) check_not_input(target_of(k));
  check_not_input(times_file);

  const InterruptGuard interrupt;
  ProgressOptions po;
  po.stage = "frames";
  po.unit = "frames";
  ProgressReporter progress(po);
  std::set<std::string> said(warnings.begin(), warnings.end());
  std::size_t done = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (interrupt.interrupted()) break;
    std::vector<std::string> w;
    cv::Mat frame = dic::read_frame(frames[k], &w);
    for (const auto& s : w)
      if (said.insert(s).second) std::cerr << "kolsky frames: warning: " << s << "\n";
    if (frame.depth() == CV_8U) frame.convertTo(frame, CV_16U);  // values kept, not scaled
    std::vector<unsigned char> tiff;
    if (!cv::imencode(".tif", frame, tiff))
      throw data::InputError(target_of(k).string(), 0, "", "TIFF encoding failed");
    write_atomically(target_of(k), tiff);
    ++done;
    progress.update(static_cast<double>(done), static_cast<double>(frames.size()));
  }
  if (info && !info->frame_time_s.empty()) {
    std::ostringstream t;
    t << "# frame times of " << file.string() << " (from the " << info->time_origin
      << "), one line per exported frame\ntime_s\n";
    for (std::size_t k = 0; k < done; ++k) t << number(info->frame_time_s[k]) << "\n";
    const std::string s = t.str();
    write_atomically(times_file, std::vector<unsigned char>(s.begin(), s.end()));
  }
  progress.finish("wrote " + std::to_string(done) + " frames");
  std::cout << "  wrote " << done << " 16-bit TIFF frames to " << dir.string() << " ("
            << target_of(0).filename().string() << " ...)"
            << (info && !info->frame_time_s.empty() ? ", times in " + times_file.string() : "")
            << "\n";
  if (done < frames.size()) {
    exit_interrupted("wrote " + std::to_string(done) + " of " + std::to_string(frames.size()) +
                     " frames before Ctrl-C");
  }
}

}  // namespace

void add_frames_command(CLI::App& app) {
  auto a = std::make_shared<FramesArgs>();
  auto* c = app.add_subcommand(
      "frames",
      "List what a camera file holds (size, count, depth, rate, times); --to exports 16-bit TIFF");
  c->add_option(
       "file", a->file,
       "A camera file (.svf, .cih, .cihx, .mraw, .cine) or any frame file kolsky dic reads")
      ->required();
  c->add_option("--to", a->to,
                "Directory for STEM_NNNN.tif frames (16-bit, values as stored) and "
                "STEM_times.txt");
  c->callback([a] { run(*a); });
}

}  // namespace kolsky::pipelines
