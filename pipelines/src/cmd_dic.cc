// `kolsky dic`: the Ncorr method over a frame sequence; writes /dic of a case file (with an
// XDMF sidecar), optional per-frame CSV files and PNG contour pictures (docs/dic.md).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "commands.h"
#include "dic_crack_record.h"
#include "dic_flags.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/data/xdmf.h"
#include "kolsky/dic/images.h"
#include "kolsky/dic/roi.h"
#include "kolsky/dic/sequence.h"
#include "kolsky/pipelines/progress.h"
#include "output_checks.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

struct DicArgs {
  std::string reference;
  std::vector<std::string> frames;
  std::string roi;
  std::string case_file;
  // Unset: Ncorr's defaults for the reference's size (dic::ncorr_defaults; 24 and 3 px for a
  // 924 x 768 Kirana frame).
  std::optional<int> subset_radius_px;
  std::optional<int> spacing_px;
  std::string interp = "biquintic";
  int strain_radius = 5;
  int threads = 2;
  double min_correlation = 0.9;
  std::string out;
  std::string csv_dir;
  std::vector<int> png_frames;
  double frame_rate_Hz = 0.0;
  std::string frame_times;
  std::vector<int> seed_px;  // x y pairs
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Prints each warning once per run (a container's warning comes with each of its frames).
void print_warnings(std::vector<std::string>* w) {
  static std::set<std::string> said;
  for (const auto& s : *w)
    if (said.insert(s).second) std::cerr << "kolsky dic: warning: " << s << "\n";
  w->clear();
}

std::string frame_name(int f) {
  std::ostringstream s;
  s << std::setw(4) << std::setfill('0') << f;
  return s.str();
}

// Filled contours of the displacement magnitude, 12 levels with lines between them, drawn over
// the reference image (the fields are Lagrangian: at the points' reference positions).
void write_png(const fs::path& path, const cv::Mat& frame, const dic::Grid& grid,
               const dic::FrameOutput& out, const DicCrackRecord& cracks) {
  cv::Mat grey8;
  double lo = 0, hi = 0;
  cv::minMaxLoc(frame, &lo, &hi);
  frame.convertTo(grey8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                  hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  cv::Mat field(grid.ny, grid.nx, CV_32F, cv::Scalar(0)),
      mask(grid.ny, grid.nx, CV_8U, cv::Scalar(0));
  double fmin = 1e300, fmax = -1e300;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (!out.point[k]) continue;
    const double m = std::hypot(out.point[k]->u, out.point[k]->v);
    field.at<float>(grid.lattice_j[k], grid.lattice_i[k]) = static_cast<float>(m);
    mask.at<unsigned char>(grid.lattice_j[k], grid.lattice_i[k]) = 255;
    fmin = std::min(fmin, m);
    fmax = std::max(fmax, m);
  }
  cv::Mat picture;
  cv::cvtColor(grey8, picture, cv::COLOR_GRAY2BGR);
  if (fmax >= fmin) {
    const int levels = 12;
    const double span = fmax > fmin ? fmax - fmin : 1.0;
    const cv::Size size((grid.nx - 1) * grid.spacing_px + 1, (grid.ny - 1) * grid.spacing_px + 1);
    cv::Mat big, big_mask;
    cv::resize(field, big, size, 0, 0, cv::INTER_LINEAR);
    cv::resize(mask, big_mask, size, 0, 0, cv::INTER_NEAREST);
    cv::Mat level(size, CV_8U);
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c) {
        const int l = std::clamp(static_cast<int>((big.at<float>(r, c) - fmin) / span * levels), 0,
                                 levels - 1);
        level.at<unsigned char>(r, c) = static_cast<unsigned char>(l * 255 / (levels - 1));
      }
    cv::Mat colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_JET);
    for (int r = 0; r < std::min(size.height, picture.rows); ++r)
      for (int c = 0; c < std::min(size.width, picture.cols); ++c) {
        if (!big_mask.at<unsigned char>(r, c)) continue;
        const bool edge = (c + 1 < size.width &&
                           level.at<unsigned char>(r, c + 1) != level.at<unsigned char>(r, c)) ||
                          (r + 1 < size.height &&
                           level.at<unsigned char>(r + 1, c) != level.at<unsigned char>(r, c));
        cv::Vec3b& p = picture.at<cv::Vec3b>(r, c);
        const cv::Vec3b q = colour.at<cv::Vec3b>(r, c);
        for (int ch = 0; ch < 3; ++ch)
          p[ch] = edge ? 0 : static_cast<unsigned char>((p[ch] + q[ch]) / 2);
      }
    std::ostringstream label;
    label << std::setprecision(3) << "|u| px: " << fmin << " (blue) to " << fmax << " (red), "
          << levels << " levels";
    cv::putText(picture, label.str(), cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(255, 255, 255), 2);
  }
  cracks.draw(picture, out.frame);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", picture, png)) {
    throw data::OutputError(path.string() + ": cannot encode the PNG");
  }
  data::write_file_atomically(path, std::string(png.begin(), png.end()));
}

void write_csv(const fs::path& path, const dic::Grid& grid, const dic::FrameOutput& out) {
  std::ostringstream csv;
  csv << "x_px,y_px,u_px,v_px,exx,eyy,exy,cc,valid\n" << std::setprecision(9);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    csv << grid.x_px[k] << ',' << grid.y_px[k] << ',';
    if (out.point[k]) {
      csv << out.point[k]->u << ',' << out.point[k]->v << ',';
      if (out.strains.green_lagrange[k]) {
        const auto& e = *out.strains.green_lagrange[k];
        csv << e.xx << ',' << e.yy << ',' << e.xy << ',';
      } else {
        csv << ",,,";
      }
      csv << out.point[k]->zncc << ",1\n";
    } else {
      csv << ",,,,,,0\n";
    }
  }
  data::write_file_atomically(path, csv.str());
}

// Reference then frames, when every one has a time in its container; else nullopt.
std::optional<std::vector<double>> container_times(const dic::FrameSource& reference,
                                                   const std::vector<dic::FrameSource>& frames) {
  std::vector<double> t;
  for (std::size_t k = 0; k <= frames.size(); ++k) {
    const auto time = dic::container_frame_time(k == 0 ? reference : frames[k - 1]);
    if (!time) return std::nullopt;
    t.push_back(*time);
  }
  return t;
}

void run(const DicArgs& a) {
  // Outputs first: a missing or read-only folder is found before any frame is read.
  data::check_output_path(a.out, "--out");
  data::check_not_an_input(a.out, "--out",
                           {{a.reference, "the reference image"}, {a.roi, "the ROI mask"}});
  if (!a.csv_dir.empty()) data::check_output_folder(a.csv_dir, "--csv");
  std::vector<std::string> warnings;
  const dic::FrameSource ref_source{a.reference, 0};
  const cv::Mat reference = dic::read_frame(ref_source, &warnings);
  print_warnings(&warnings);
  const std::vector<dic::FrameSource> frames = dic::expand_sequence(a.frames);
  if (frames.empty()) throw data::InputError("--frames: no frames given");

  // Region of interest.
  dic::Roi roi;
  std::optional<data::Scenario> scenario;
  if (!a.roi.empty()) {
    const cv::Mat mask = dic::read_frame({a.roi, 0}, &warnings);
    print_warnings(&warnings);
    if (mask.size() != reference.size()) {
      throw data::InputError(a.roi, 0, "", "ROI mask size differs from the reference image");
    }
    roi = dic::make_roi(mask);
  } else if (!a.case_file.empty()) {
    const data::CaseReader reader(a.case_file);
    scenario = data::read_setup(reader);
    roi = dic::make_roi(
        dic::specimen_mask(scenario->specimen, scenario->camera, reference.cols, reference.rows));
  } else {
    roi = dic::whole_frame_roi(reference.cols, reference.rows);
  }
  if (roi.region_count == 0) throw data::InputError("ROI is empty");

  dic::SequenceOptions so;
  const dic::NcorrDefaults ncorr = dic::ncorr_defaults(reference.cols, reference.rows);
  so.correlation.subset_radius_px = a.subset_radius_px.value_or(ncorr.subset_radius_px);
  so.correlation.spacing_px = a.spacing_px.value_or(ncorr.spacing_px);
  so.correlation.num_threads = a.threads;
  so.correlation.min_correlation = a.min_correlation;
  so.correlation.interpolation =
      a.interp == "bicubic" ? dic::Interpolation::bicubic : dic::Interpolation::biquintic;
  for (std::size_t i = 0; i + 1 < a.seed_px.size(); i += 2) {
    so.correlation.seeds_px.emplace_back(a.seed_px[i], a.seed_px[i + 1]);
  }
  so.strain.radius_grid_points = a.strain_radius;
  std::string error;
  if (!so.validate(&error)) throw data::InputError("kolsky dic: " + error);

  // Frame times.
  std::vector<double> times;
  // The camera's own times (camera_files.h), when the reference and every frame come from
  // containers that give them; an explicit --frame-rate-Hz or --frame-times wins.
  std::optional<std::vector<double>> from_containers;
  if (a.frame_times.empty() && a.frame_rate_Hz <= 0) {
    from_containers = container_times(ref_source, frames);
  }
  const bool times_from_camera = from_containers.has_value();
  if (!a.frame_times.empty()) {
    times = dic::read_frame_times(a.frame_times, static_cast<int>(frames.size()) + 1);
  } else if (times_from_camera) {
    times = std::move(*from_containers);
    std::cout << "kolsky dic: frame times from the camera file(s)";
    if (scenario && scenario->camera.frame_rate_Hz > 0)
      std::cout << " (not from the case's camera rate, " << scenario->camera.frame_rate_Hz
                << " Hz)";
    std::cout << "\n";
  } else {
    const double rate = a.frame_rate_Hz > 0 ? a.frame_rate_Hz
                        : scenario          ? scenario->camera.frame_rate_Hz
                                            : 0.0;
    times = rate > 0
                ? dic::frame_times_from_rate(static_cast<int>(frames.size()) + 1, rate,
                                             scenario ? scenario->camera.first_frame_time_s : 0.0)
                : std::vector<double>();
  }

  check_dic_request({reference.cols, reference.rows, frames.size(), a.seed_px, a.png_frames, times,
                     !a.frame_times.empty() ? "--frame-times"
                     : times_from_camera    ? "the camera file's frame times"
                                            : "--frame-rate-Hz"});
  const auto& o = so.correlation;
  std::cout << "kolsky dic: reference " << a.reference << " (" << reference.cols << " x "
            << reference.rows << " px, " << (reference.depth() == CV_16U ? 16 : 8)
            << "-bit container), " << frames.size() << " frames, ROI " << roi.region_count
            << " region(s)\n"
            << "  settings (Ncorr's defaults for the frame size unless given): subset radius "
            << o.subset_radius_px << " px" << (a.subset_radius_px ? "" : " (Ncorr default)")
            << ", spacing " << o.spacing_px << " px" << (a.spacing_px ? "" : " (Ncorr default)")
            << ", interpolation " << dic::interpolation_name(o.interpolation) << ", ZNCC cutoff "
            << o.min_correlation << ", convergence " << o.convergence_tolerance_px
            << " px, max iterations " << o.max_iterations << ", min subset fraction "
            << o.min_subset_fraction << ", discontinuity truncation "
            << (o.truncate_discontinuities ? "on" : "off") << ", strain radius "
            << so.strain.radius_grid_points << " grid steps, threads " << o.num_threads
            << ", reference update below " << so.update_below_valid_ratio
            << " of the valid fraction\n";

  dic::SequenceAnalysis seq(reference, roi, so);
  const dic::Grid& grid = seq.grid();
  std::cout << "  grid: " << grid.size() << " points\n";
  const auto n = static_cast<Eigen::Index>(grid.size());
  const auto nf = static_cast<Eigen::Index>(frames.size());
  data::RowMatrixXd u(nf, n), v(nf, n), exx(nf, n), eyy(nf, n), exy(nf, n), cc(nf, n);
  data::RowMatrixXd axx(nf, n), ayy(nf, n), axy(nf, n);
  data::RowMatrixXi valid(nf, n), status(nf, n);
  std::vector<std::int64_t> reference_frame(frames.size());
  const std::set<int> png(a.png_frames.begin(), a.png_frames.end());
  if (!a.csv_dir.empty()) fs::create_directories(a.csv_dir);
  DicCrackRecord cracks(grid, o.subset_radius_px, so.cracks,
                        scenario ? std::optional<data::Camera>(scenario->camera) : std::nullopt);
  // Ctrl-C is checked between frames: the frames done so far are written to /dic, marked
  // termination = "interrupted", and the command exits with status 130.
  const InterruptGuard interrupt;
  ProgressOptions po;
  po.stage = "dic";
  po.unit = "frames";
  ProgressReporter progress(po);
  // The per-frame lines go to stdout, except when stdout and stderr are both the terminal (the
  // progress line then carries the latest frame's figures).
  const bool frame_lines = !(progress.terminal() && ::isatty(STDOUT_FILENO) == 1);
  std::size_t done = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (interrupt.interrupted()) break;
    const cv::Mat frame = dic::read_frame(frames[f], &warnings);
    print_warnings(&warnings);
    if (frame.size() != reference.size()) {
      throw data::InputError(frames[f].name(), 0, "",
                             "frame is " + std::to_string(frame.cols) + " x " +
                                 std::to_string(frame.rows) + " px, the reference " +
                                 std::to_string(reference.cols) + " x " +
                                 std::to_string(reference.rows));
    }
    const dic::FrameOutput out = seq.add(frame);
    const auto r = static_cast<Eigen::Index>(f);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& p = out.point[static_cast<std::size_t>(k)];
      const auto& gl = out.strains.green_lagrange[static_cast<std::size_t>(k)];
      const auto& ea = out.strains.eulerian_almansi[static_cast<std::size_t>(k)];
      valid(r, k) = p ? 1 : 0;
      status(r, k) = static_cast<int>(out.status[static_cast<std::size_t>(k)]);
      u(r, k) = p ? p->u : kNaN;
      v(r, k) = p ? p->v : kNaN;
      cc(r, k) = p ? p->zncc : kNaN;
      exx(r, k) = gl ? gl->xx : kNaN;
      eyy(r, k) = gl ? gl->yy : kNaN;
      exy(r, k) = gl ? gl->xy : kNaN;
      axx(r, k) = ea ? ea->xx : kNaN;
      ayy(r, k) = ea ? ea->yy : kNaN;
      axy(r, k) = ea ? ea->xy : kNaN;
    }
    reference_frame[f] = out.reference_frame;
    cracks.add(static_cast<int>(f) + 1,
               times.empty() ? std::numeric_limits<double>::quiet_NaN() : times[f + 1], out.cracks);
    done = f + 1;
    std::ostringstream tracked;
    tracked << std::fixed << std::setprecision(1)
            << 100.0 * out.valid_count() / std::max<std::size_t>(1, grid.size())
            << " % tracked, reference frame " << out.reference_frame
            << (out.reference_updated ? " (updated)" : "");
    if (frame_lines) {
      std::cout << "  frame " << f + 1 << "/" << frames.size() << " " << frames[f].name() << ": "
                << tracked.str() << ", " << std::fixed << std::setprecision(2)
                << out.summary.seconds << " s; " << out.summary.message << "\n"
                << std::defaultfloat << std::flush;
    }
    progress.update(static_cast<double>(done), static_cast<double>(frames.size()),
                    "frame " + std::to_string(f + 1) + ": " + tracked.str());
    const int number = static_cast<int>(f) + 1;
    if (!a.csv_dir.empty()) {
      write_csv(fs::path(a.csv_dir) / ("frame_" + frame_name(number) + ".csv"), grid, out);
    }
    if (png.count(number)) {
      const fs::path p = fs::path(a.out).parent_path() /
                         (fs::path(a.out).stem().string() + ".dic_" + frame_name(number) + ".png");
      write_png(p, reference, grid, out, cracks);
      std::cout << "  picture: " << p.string() << "\n";
    }
  }

  const bool interrupted = done < frames.size();
  progress.finish(interrupted ? "interrupted after " + std::to_string(done) + " of " +
                                    std::to_string(frames.size()) + " frames"
                              : "finished");
  if (done == 0) exit_interrupted("no frame was analysed; " + a.out + " is unchanged");
  const auto nd = static_cast<Eigen::Index>(done);
  for (data::RowMatrixXd* m : {&u, &v, &exx, &eyy, &exy, &cc, &axx, &ayy, &axy}) {
    m->conservativeResize(nd, n);
  }
  valid.conservativeResize(nd, n);
  status.conservativeResize(nd, n);
  reference_frame.resize(done);

  // /dic: grid, per-frame matrices (frames x points; NaN where valid = 0) and per-frame groups
  // for the XDMF sidecar.
  std::vector<double> xs(grid.size()), ys(grid.size());
  std::vector<std::int64_t> rows(grid.size()), cols(grid.size());
  data::RowMatrixXd xy(n, 2);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    xs[k] = grid.x_px[k];
    ys[k] = grid.y_px[k];
    rows[k] = grid.lattice_j[k];
    cols[k] = grid.lattice_i[k];
    xy(static_cast<Eigen::Index>(k), 0) = xs[k];
    xy(static_cast<Eigen::Index>(k), 1) = ys[k];
  }
  std::vector<double> frame_time(done);
  for (std::size_t f = 0; f < done; ++f) {
    frame_time[f] = times.empty() ? static_cast<double>(f + 1) : times[f + 1];
  }
  std::vector<std::int64_t> camera_frame(done);
  for (std::size_t f = 0; f < done; ++f) camera_frame[f] = static_cast<std::int64_t>(f) + 1;
  // One transaction; an interrupted run never replaces a finished /dic (it goes beside it).
  data::CaseTransaction transaction(a.out, case_write_options(interrupted));
  transaction.replace("/dic", [&](data::GroupWriter& g) {
    g.set_attribute("method", std::string("Ncorr (IC-GN, first-order, ZNSSD, RG-DIC)"));
    g.set_attribute("reference_image", a.reference);
    g.set_attribute("subset_radius_px", static_cast<std::int64_t>(o.subset_radius_px));
    g.set_attribute("spacing_px", static_cast<std::int64_t>(o.spacing_px));
    g.set_attribute("interpolation", std::string(dic::interpolation_name(o.interpolation)));
    g.set_attribute("min_correlation", o.min_correlation);
    g.set_attribute("strain_radius_grid_points",
                    static_cast<std::int64_t>(so.strain.radius_grid_points));
    g.set_attribute("frame_times_known", static_cast<std::int64_t>(times.empty() ? 0 : 1));
    if (scenario) g.set_attribute("pixel_size_m", scenario->camera.pixel_size_m);
    g.set_attribute("termination", std::string(interrupted ? "interrupted" : "finished"));
    g.set_attribute("frames_requested", static_cast<std::int64_t>(frames.size()));
    g.write("x_px", xs, "px");
    g.write("y_px", ys, "px");
    g.write("grid_xy_px", xy, "px");
    g.write("grid_row", rows, "1");
    g.write("grid_col", cols, "1");
    g.write("frame_time_s", frame_time, times.empty() ? "1" : "s");
    g.write("camera_frame", camera_frame, "1");
    g.write("reference_frame", reference_frame, "1");
    g.write("u_px", u, "px");
    g.write("v_px", v, "px");
    g.write("exx", exx, "1");
    g.write("eyy", eyy, "1");
    g.write("exy", exy, "1");
    g.write("exx_eulerian", axx, "1");
    g.write("eyy_eulerian", ayy, "1");
    g.write("exy_eulerian", axy, "1");
    g.write("cc", cc, "1");
    g.write("valid", valid, "1");
    g.write("status", status, "1");
    {
      std::string names;
      for (int c = 0; c < dic::kPointStatusCount; ++c) {
        names += (c ? "," : "") + std::string(dic::status_name(static_cast<dic::PointStatus>(c)));
      }
      g.set_attribute("status_names", names);
    }
    cracks.write(g);
    data::GroupWriter fg = g.subgroup("frames");
    for (Eigen::Index f = 0; f < nd; ++f) {
      data::GroupWriter one = fg.subgroup(frame_name(static_cast<int>(f) + 1));
      data::RowMatrixXd d(n, 2), e(n, 3);
      d.col(0) = u.row(f).transpose();
      d.col(1) = v.row(f).transpose();
      e.col(0) = exx.row(f).transpose();
      e.col(1) = eyy.row(f).transpose();
      e.col(2) = exy.row(f).transpose();
      one.write("displacement_px", d, "px");
      one.write("strain", e, "1");
      one.write("cc", std::vector<double>(cc.row(f).begin(), cc.row(f).end()), "1");
      std::vector<double> vd(static_cast<std::size_t>(n));
      for (Eigen::Index k = 0; k < n; ++k)
        vd[static_cast<std::size_t>(k)] = static_cast<double>(valid(f, k));
      one.write("valid", vd, "1");
    }
  });
  const data::CommitResult written = transaction.commit();
  report_commit(written);
  data::XdmfSeries series;
  series.name = "dic";
  series.geometry_path = "/dic/grid_xy_px";
  series.node_count = static_cast<int>(n);
  series.times_s = frame_time;
  for (Eigen::Index f = 0; f < nd; ++f) {
    const std::string base = "/dic/frames/" + frame_name(static_cast<int>(f) + 1);
    series.attributes.push_back(
        {{"displacement_px", base + "/displacement_px", data::XdmfCenter::node, static_cast<int>(n),
          2},
         {"strain", base + "/strain", data::XdmfCenter::node, static_cast<int>(n), 3},
         {"cc", base + "/cc", data::XdmfCenter::node, static_cast<int>(n), 1},
         {"valid", base + "/valid", data::XdmfCenter::node, static_cast<int>(n), 1}});
  }
  if (!a.csv_dir.empty()) cracks.write_csv(a.csv_dir);
  std::cout << "  cracks: " << cracks.summary() << "\n";
  const fs::path out_path(written.written_to);
  const fs::path xdmf = out_path.parent_path() / (out_path.stem().string() + ".dic.xdmf");
  data::write_xdmf(xdmf, out_path.filename().string(), series);
  std::cout << "  wrote /dic of " << out_path.string() << " and " << xdmf.string()
            << (a.csv_dir.empty() ? "" : ", CSV in " + a.csv_dir) << "; reference updates "
            << seq.reference_updates() << "\n";
  if (interrupted) {
    exit_interrupted(out_path.string() + " /dic holds the " + std::to_string(done) + " of " +
                     std::to_string(frames.size()) + " frames analysed before Ctrl-C");
  }
}

}  // namespace

void add_dic_command(CLI::App& app) {
  auto a = std::make_shared<DicArgs>();
  auto* c = app.add_subcommand(
      "dic",
      "Digital image correlation of a frame sequence (Ncorr method) into /dic of a case file");
  c->add_option("--reference", a->reference, "Reference image (first configuration)")->required();
  c->add_option(
       "--frames", a->frames,
       "Frames: files, globs (frame_*.tif), numbered patterns (frame_%04d.tif), "
       "multi-page TIFF or camera files (.svf, .cih/.cihx/.mraw, .cine; frame times from the file)")
      ->required();
  auto* roi = c->add_option("--roi", a->roi, "ROI mask image (non-zero inside)");
  c->add_option("--case", a->case_file,
                "Case file whose /setup scenario gives the ROI (specimen minus flaws)")
      ->excludes(roi);
  c->add_option("--subset-radius", a->subset_radius_px,
                "Subset radius in px (default: Ncorr's for the frame size, 24 at 924 x 768)");
  c->add_option("--spacing", a->spacing_px,
                "Grid spacing in px (default: Ncorr's for the frame size, 3 at 924 x 768)");
  c->add_option("--interp", a->interp, "biquintic (default) or bicubic")
      ->check(CLI::IsMember({"biquintic", "bicubic"}));
  c->add_option("--strain-radius", a->strain_radius,
                "Strain window radius in grid steps (default 5)");
  c->add_option("--threads", a->threads, "OpenMP threads (default 2)");
  c->add_option("--min-cc", a->min_correlation, "ZNCC cutoff of a valid point (default 0.9)");
  c->add_option("--seed", a->seed_px, "Seed pixel x y (repeatable pairs)")->expected(0, -1);
  c->add_option("--frame-rate-Hz", a->frame_rate_Hz,
                "Frame rate (default: the camera file's times, else the case's camera)");
  c->add_option("--frame-times", a->frame_times,
                "Text file of frame times in s, reference first (overrides the frame rate)");
  c->add_option("--out", a->out, "Case file (HDF5) to write /dic into (created if absent)")
      ->required();
  c->add_option("--csv", a->csv_dir, "Directory for frame_NNNN.csv files");
  c->add_option("--png-frames", a->png_frames, "Frame numbers (1-based) to draw as PNG contours")
      ->delimiter(',');
  c->callback([a, c] {
    if (a->seed_px.size() % 2) throw data::InputError("--seed: give x y pairs");
    if (c->count("--frame-rate-Hz") > 0) check_frame_rate(a->frame_rate_Hz);
    run(*a);
  });
}

}  // namespace kolsky::pipelines
