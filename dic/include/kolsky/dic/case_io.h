#pragma once
// /dic of the case file (docs/case-file.md): the one writer (kolsky dic, the DIC stage) and the
// one reader (the report, the calibrator). Frames x points matrices, one row per deformed frame
// done, NaN where a point is not valid; the grid as the first reference's lattice.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/dic/correlate.h"
#include "kolsky/dic/sequence.h"

namespace kolsky::dic {

// What `kolsky dic` writes, collected frame by frame.
struct DicCaseRecord {
  // Group attributes.
  std::string reference_image;
  int subset_radius_px = 0, spacing_px = 0;
  Interpolation interpolation = Interpolation::biquintic;
  double min_correlation = 0.0;
  int strain_radius_grid_points = 0;
  std::optional<double> pixel_size_m;  // from the case's camera, when known
  bool interrupted = false;            // termination = "interrupted": fewer frames than requested
  int frames_requested = 0;
  // Frame times, reference first (size frames_requested + 1), or empty when unknown: then
  // /dic/frame_time_s holds frame numbers with unit "1".
  std::vector<double> times_s;
  // The grid and one row per frame added.
  Grid grid;
  std::vector<std::int64_t> reference_frame;
  data::RowMatrixXd u_px, v_px, exx, eyy, exy, exx_eulerian, eyy_eulerian, exy_eulerian, cc,
      displacement_sd_px;
  data::RowMatrixXi valid, status;

  // Sizes the matrices for `frames_requested` frames of `grid`.
  void start(const Grid& grid, int frames_requested);
  // Stores frame `out` (out.frame is its 1-based number, in order).
  void add(const FrameOutput& out);
  int frames_done() const { return frames_done_; }
  // Drops the rows of frames not done (an interrupted run).
  void trim();
  // /dic/frame_time_s of the frames done: times, or frame numbers without times.
  std::vector<double> frame_time_s() const;

 private:
  int frames_done_ = 0;
};

// Writes the datasets and attributes of /dic into `g` (the group of a transaction); `extra` adds
// subgroups of other owners (the crack record, /dic/cracks), may be empty.
void write_dic_group(data::GroupWriter& g, const DicCaseRecord& record,
                     const std::function<void(data::GroupWriter&)>& extra = {});
// The XDMF sidecar CASE.dic.xdmf beside `case_path` (returned).
std::filesystem::path write_dic_xdmf(const std::filesystem::path& case_path,
                                     const DicCaseRecord& record);

// /dic as read: frames x points matrices and the grid.
struct DicCaseFields {
  std::vector<double> x_px, y_px;                // reference positions of the grid points
  std::vector<std::int64_t> grid_row, grid_col;  // lattice indices; empty when not stored
  std::vector<double> frame_time_s;              // s, or frame numbers (frame_time_unit "1")
  std::string frame_time_unit;
  std::vector<std::int64_t> camera_frame;  // empty when not stored
  data::RowMatrixXd u_px, v_px;            // frames x points
  data::RowMatrixXi valid;                 // 1 where the point correlated
};

// None when the case file holds no DIC displacements (/dic/u_px or /dic/x_px absent). Throws
// data::CaseFileError naming the file and the dataset when shapes disagree (transposed, empty,
// short) or a dataset has the wrong type.
std::optional<DicCaseFields> read_dic_fields(const data::CaseReader& reader);

}  // namespace kolsky::dic
