#include "kolsky/pipelines/dic_stage.h"

#include <algorithm>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "dic_crack_record.h"
#include "dic_flags.h"
#include "dic_frame_files.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/case_io.h"
#include "kolsky/dic/images.h"
#include "kolsky/dic/roi.h"
#include "kolsky/dic/sequence.h"
#include "output_checks.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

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

// The frame readers' warnings, each said once per run (a container's comes with each frame).
class Warnings {
 public:
  explicit Warnings(const StageCallbacks& cb) : cb_(cb) {}
  std::vector<std::string>* sink() { return &pending_; }
  void flush() {
    for (const auto& s : pending_) {
      if (said_.insert(s).second) cb_.say("kolsky dic: warning: " + s);
    }
    pending_.clear();
  }

 private:
  const StageCallbacks& cb_;
  std::vector<std::string> pending_;
  std::set<std::string> said_;
};

std::string settings_line(const dic::SequenceOptions& so, const DicStageOptions& a) {
  const auto& o = so.correlation;
  std::ostringstream s;
  s << "  settings (Ncorr's defaults for the frame size unless given): subset radius "
    << o.subset_radius_px << " px" << (a.subset_radius_px ? "" : " (Ncorr default)") << ", spacing "
    << o.spacing_px << " px" << (a.spacing_px ? "" : " (Ncorr default)") << ", interpolation "
    << dic::interpolation_name(o.interpolation) << ", ZNCC cutoff " << o.min_correlation
    << ", convergence " << o.convergence_tolerance_px << " px, max iterations " << o.max_iterations
    << ", min subset fraction " << o.min_subset_fraction << ", discontinuity truncation "
    << (o.truncate_discontinuities ? "on" : "off") << ", strain radius "
    << so.strain.radius_grid_points << " grid steps, threads " << o.num_threads
    << ", reference update below " << so.update_below_valid_ratio << " of the valid fraction";
  return s.str();
}

}  // namespace

bool DicStageOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (reference.empty()) return fail("--reference: the reference image is required");
  if (case_path.empty()) return fail("--out: the case file is required");
  if (seed_px.size() % 2) return fail("--seed: give x y pairs");
  if (!roi_mask.empty() && !scenario_case.empty()) return fail("--roi excludes --case");
  return true;
}

DicStageSummary dic_stage(const DicStageOptions& a) {
  std::string error;
  if (!a.validate(&error)) throw data::InputError(error);
  const StageCallbacks& cb = a.callbacks;
  // Outputs first: a missing or read-only folder is found before any frame is read.
  data::check_output_path(a.case_path, "--out");
  data::check_not_an_input(a.case_path, "--out",
                           {{a.reference, "the reference image"}, {a.roi_mask, "the ROI mask"}});
  if (!a.csv_dir.empty()) data::check_output_folder(a.csv_dir, "--csv");
  if (a.frame_rate_Hz != 0.0) check_frame_rate(a.frame_rate_Hz);
  Warnings warnings(cb);
  const dic::FrameSource ref_source{a.reference.string(), 0};
  const cv::Mat reference = dic::read_frame(ref_source, warnings.sink());
  warnings.flush();
  const std::vector<dic::FrameSource> frames = dic::expand_sequence(a.frames);
  if (frames.empty()) throw data::InputError("--frames: no frames given");

  // Region of interest.
  dic::Roi roi;
  std::optional<data::Scenario> scenario;
  if (!a.roi_mask.empty()) {
    const cv::Mat mask = dic::read_frame({a.roi_mask.string(), 0}, warnings.sink());
    warnings.flush();
    if (mask.size() != reference.size()) {
      throw data::InputError(a.roi_mask.string(), 0, "",
                             "ROI mask size differs from the reference image");
    }
    roi = dic::make_roi(mask);
  } else if (!a.scenario_case.empty()) {
    const data::CaseReader reader(a.scenario_case);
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
  so.correlation.num_threads = a.num_threads;
  so.correlation.min_correlation = a.min_correlation;
  so.correlation.interpolation = a.interpolation;
  for (std::size_t i = 0; i + 1 < a.seed_px.size(); i += 2) {
    so.correlation.seeds_px.emplace_back(a.seed_px[i], a.seed_px[i + 1]);
  }
  so.strain.radius_grid_points = a.strain_radius_grid_points;
  if (!so.validate(&error)) throw data::InputError("kolsky dic: " + error);

  // Frame times. The camera's own times (camera_files.h), when the reference and every frame
  // come from containers that give them; an explicit rate or times file wins.
  std::vector<double> times;
  std::optional<std::vector<double>> from_containers;
  if (a.frame_times_file.empty() && a.frame_rate_Hz <= 0) {
    from_containers = container_times(ref_source, frames);
  }
  const bool times_from_camera = from_containers.has_value();
  if (!a.frame_times_file.empty()) {
    times = dic::read_frame_times(a.frame_times_file.string(), static_cast<int>(frames.size()) + 1);
  } else if (times_from_camera) {
    times = std::move(*from_containers);
    std::ostringstream line;
    line << "kolsky dic: frame times from the camera file(s)";
    if (scenario && scenario->camera.frame_rate_Hz > 0)
      line << " (not from the case's camera rate, " << scenario->camera.frame_rate_Hz << " Hz)";
    cb.record(line.str());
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
                     !a.frame_times_file.empty() ? "--frame-times"
                     : times_from_camera         ? "the camera file's frame times"
                                                 : "--frame-rate-Hz"});
  {
    std::ostringstream line;
    line << "kolsky dic: reference " << a.reference.string() << " (" << reference.cols << " x "
         << reference.rows << " px, " << (reference.depth() == CV_16U ? 16 : 8)
         << "-bit container), " << frames.size() << " frames, ROI " << roi.region_count
         << " region(s)";
    cb.record(line.str());
    cb.record(settings_line(so, a));
  }

  dic::SequenceAnalysis seq(reference, roi, so);
  const dic::Grid& grid = seq.grid();
  cb.record("  grid: " + std::to_string(grid.size()) + " points");
  dic::DicCaseRecord record;
  record.start(grid, static_cast<int>(frames.size()));
  record.reference_image = a.reference.string();
  record.subset_radius_px = so.correlation.subset_radius_px;
  record.spacing_px = so.correlation.spacing_px;
  record.interpolation = so.correlation.interpolation;
  record.min_correlation = so.correlation.min_correlation;
  record.strain_radius_grid_points = so.strain.radius_grid_points;
  if (scenario) record.pixel_size_m = scenario->camera.pixel_size_m;
  record.times_s = times;
  const std::set<int> png(a.png_frames.begin(), a.png_frames.end());
  if (!a.csv_dir.empty()) fs::create_directories(a.csv_dir);
  DicCrackRecord cracks(grid, so.correlation.subset_radius_px, so.cracks,
                        scenario ? std::optional<data::Camera>(scenario->camera) : std::nullopt);
  DicStageSummary summary;
  summary.frames_requested = static_cast<int>(frames.size());
  summary.grid_points = static_cast<int>(grid.size());
  // The interrupt flag is checked between frames: the frames done so far are written to /dic,
  // marked termination = "interrupted".
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (cb.interrupted()) break;
    const cv::Mat frame = dic::read_frame(frames[f], warnings.sink());
    warnings.flush();
    if (frame.size() != reference.size()) {
      throw data::InputError(frames[f].name(), 0, "",
                             "frame is " + std::to_string(frame.cols) + " x " +
                                 std::to_string(frame.rows) + " px, the reference " +
                                 std::to_string(reference.cols) + " x " +
                                 std::to_string(reference.rows));
    }
    const dic::FrameOutput out = seq.add(frame);
    record.add(out);
    const int number = static_cast<int>(f) + 1;
    cracks.add(number, times.empty() ? std::numeric_limits<double>::quiet_NaN() : times[f + 1],
               out.cracks);
    if (a.on_frame) {
      DicStageOptions::FrameDone done;
      done.number = number;
      done.total = static_cast<int>(frames.size());
      done.name = frames[f].name();
      done.tracked_percent = 100.0 * out.valid_count() / std::max<std::size_t>(1, grid.size());
      done.reference_frame = out.reference_frame;
      done.reference_updated = out.reference_updated;
      done.seconds = out.summary.seconds;
      done.message = out.summary.message;
      a.on_frame(done);
    }
    if (cb.progress) cb.progress("dic", number, static_cast<double>(frames.size()));
    if (!a.csv_dir.empty()) {
      detail::write_csv(a.csv_dir / ("frame_" + detail::frame_name(number) + ".csv"), grid, out);
    }
    if (png.count(number)) {
      const fs::path p = a.case_path.parent_path() / (a.case_path.stem().string() + ".dic_" +
                                                      detail::frame_name(number) + ".png");
      detail::write_png(p, reference, grid, out, cracks);
      cb.record("  picture: " + p.string());
    }
  }
  summary.frames_done = record.frames_done();
  const bool interrupted = summary.frames_done < summary.frames_requested;
  summary.termination = interrupted ? StageTermination::interrupted : StageTermination::finished;
  if (summary.frames_done == 0) {
    summary.message = "no frame was analysed; " + a.case_path.string() + " is unchanged";
    return summary;
  }
  record.trim();
  record.interrupted = interrupted;
  // One transaction; an interrupted run never replaces a finished /dic (it goes beside it).
  data::CaseTransaction transaction(a.case_path, case_write_options(interrupted));
  transaction.replace("/dic", [&](data::GroupWriter& g) {
    dic::write_dic_group(g, record, [&](data::GroupWriter& dic) { cracks.write(dic); });
  });
  summary.written = transaction.commit();
  if (const auto note = commit_note(summary.written)) cb.say(*note);
  if (!a.csv_dir.empty()) cracks.write_csv(a.csv_dir);
  summary.cracks = cracks.summary();
  cb.record("  cracks: " + summary.cracks);
  summary.xdmf = dic::write_dic_xdmf(summary.written.written_to, record);
  summary.reference_updates = seq.reference_updates();
  const std::string out_path = summary.written.written_to.string();
  cb.record("  wrote /dic of " + out_path + " and " + summary.xdmf.string() +
            (a.csv_dir.empty() ? "" : ", CSV in " + a.csv_dir.string()) + "; reference updates " +
            std::to_string(summary.reference_updates));
  if (interrupted) {
    summary.message = out_path + " /dic holds the " + std::to_string(summary.frames_done) + " of " +
                      std::to_string(summary.frames_requested) + " frames analysed before Ctrl-C";
  }
  return summary;
}

}  // namespace kolsky::pipelines
