// `kolsky dic`: the Ncorr method over a frame sequence; writes /dic of a case file (with an
// XDMF sidecar), optional per-frame CSV files and PNG contour pictures (docs/dic.md).
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "dic_flags.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/dic_stage.h"
#include "kolsky/pipelines/progress.h"
#include "stage_printer.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {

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

void run(const DicArgs& a) {
  DicStageOptions o;
  o.reference = a.reference;
  o.frames = a.frames;
  o.roi_mask = a.roi;
  o.scenario_case = a.case_file;
  o.subset_radius_px = a.subset_radius_px;
  o.spacing_px = a.spacing_px;
  o.interpolation =
      a.interp == "bicubic" ? dic::Interpolation::bicubic : dic::Interpolation::biquintic;
  o.strain_radius_grid_points = a.strain_radius;
  o.num_threads = a.threads;
  o.min_correlation = a.min_correlation;
  o.seed_px = a.seed_px;
  o.frame_times_file = a.frame_times;
  o.frame_rate_Hz = a.frame_rate_Hz;
  o.case_path = a.out;
  o.csv_dir = a.csv_dir;
  o.png_frames = a.png_frames;
  // Ctrl-C is checked between frames: the frames done so far are written to /dic, marked
  // termination = "interrupted", and the command exits with status 130.
  const InterruptGuard interrupt;
  StageProgressPrinter printer("dic", "frames");
  o.callbacks = printer.callbacks(interrupt.flag());
  o.callbacks.progress = nullptr;  // on_frame below carries the frame's figures
  o.on_frame = [&](const DicStageOptions::FrameDone& f) {
    std::ostringstream tracked;
    tracked << std::fixed << std::setprecision(1) << f.tracked_percent
            << " % tracked, reference frame " << f.reference_frame
            << (f.reference_updated ? " (updated)" : "");
    // The per-frame lines go to stdout, except when stdout and stderr are both the terminal
    // (the progress line then carries the latest frame's figures).
    ProgressReporter& progress = printer.reporter();
    if (!(progress.terminal() && ::isatty(STDOUT_FILENO) == 1)) {
      std::cout << "  frame " << f.number << "/" << f.total << " " << f.name << ": "
                << tracked.str() << ", " << std::fixed << std::setprecision(2) << f.seconds
                << " s; " << f.message << "\n"
                << std::defaultfloat << std::flush;
    }
    progress.update(f.number, f.total, "frame " + std::to_string(f.number) + ": " + tracked.str());
  };
  const DicStageSummary r = dic_stage(o);
  const bool interrupted = r.termination == StageTermination::interrupted;
  printer.finish(interrupted ? "interrupted after " + std::to_string(r.frames_done) + " of " +
                                   std::to_string(r.frames_requested) + " frames"
                             : "finished");
  if (interrupted) exit_interrupted(r.message);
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
  add_threads_option(c, &a->threads, "OpenMP threads (default 2)");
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
