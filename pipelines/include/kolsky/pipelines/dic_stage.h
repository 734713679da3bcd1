#pragma once
// The DIC stage (`kolsky dic`): the Ncorr method over a frame sequence into /dic of a case file
// (written by the dic module, kolsky/dic/case_io.h, with /dic/cracks and the XDMF sidecar), with
// optional per-frame CSV files and PNG contour pictures (docs/dic.md).
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/case_transaction.h"
#include "kolsky/dic/bspline.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

struct DicStageOptions {
  std::filesystem::path reference;  // reference image (--reference)
  // Files, globs, numbered patterns, multi-page TIFF or camera files (dic::expand_sequence).
  std::vector<std::string> frames;
  std::filesystem::path roi_mask;       // --roi; empty: from scenario_case, else the whole frame
  std::filesystem::path scenario_case;  // --case: its /setup gives the ROI, camera and rate
  std::optional<int> subset_radius_px;  // unset: Ncorr's default for the frame size
  std::optional<int> spacing_px;        // likewise
  dic::Interpolation interpolation = dic::Interpolation::biquintic;
  int strain_radius_grid_points = 5;
  int num_threads = 2;
  double min_correlation = 0.9;
  std::vector<int> seed_px;  // x y pairs
  // Frame times, reference first: a text file (wins), a rate (> 0), else the camera files'
  // own times, else the case's camera rate, else unknown.
  std::filesystem::path frame_times_file;
  double frame_rate_Hz = 0.0;
  std::filesystem::path case_path;  // required (--out)
  std::filesystem::path csv_dir;    // empty: no frame_NNNN.csv (--csv)
  std::vector<int> png_frames;      // 1-based frames drawn beside the case file
  // Progress: phase "dic", frames done of frames requested. Notices: warnings of the frame
  // readers, each once. Log: the settings, the grid, the pictures, the cracks, the files written.
  StageCallbacks callbacks;
  // After each frame, may be empty.
  struct FrameDone {
    int number = 0, total = 0;  // 1-based
    std::string name;           // of the frame's source
    double tracked_percent = 0.0;
    int reference_frame = 0;
    bool reference_updated = false;
    double seconds = 0.0;
    std::string message;  // the correlation's summary
  };
  std::function<void(const FrameDone&)> on_frame;

  bool validate(std::string* error) const;
};

struct DicStageSummary {
  StageTermination termination = StageTermination::failed;
  std::string message;
  int frames_done = 0, frames_requested = 0;
  int grid_points = 0;
  int reference_updates = 0;
  std::string cracks;          // one line: the cracks measured
  data::CommitResult written;  // empty written_to when no frame was done
  std::filesystem::path xdmf;
};

// Throws data::InputError for bad options, images or frame times (before any frame is
// correlated, except a frame of another size, found when it is read), data::CaseFileError and
// data::OutputError for outputs that cannot be written. Interrupted before the first frame:
// nothing is written.
DicStageSummary dic_stage(const DicStageOptions& options);

}  // namespace kolsky::pipelines
