#pragma once
// Cracks of the simulation against cracks of the experiment (issue 22, point 4; docs/dic.md 9d).
//
// Simulated side (a case file's /simulation): the open cracks as docs/study.md counts them,
// chains of fully open edges (both semi-springs' open times at or before the frame's time)
// joined at shared mesh vertices, at least `min_length_m` long (solver::open_crack_chains),
// mapped into the camera frame at their reference positions (docs/conventions.md:
// image x = centre_x + x / pixel_size, image y = centre_y - y / pixel_size), the positions the
// DIC's paths are given in (the first reference image). Open edges only accumulate, so each
// chain at a frame lies inside one chain of the last frame: a simulated crack is a chain of the
// last DIC frame, and its initiation `formed_s` the time its first part reached the minimum
// length.
//
// Measured side (the case file's /dic/cracks, written by `kolsky dic`): each DIC crack's path at
// the last frame it was seen, its initiation frame and time, the openings at its vertices.
//
// Matching: each DIC crack is compared with the simulated cracks as they were at its frame; the
// mean distance from its vertices to a simulated crack's open edges decides, nearest first,
// one-to-one, within `match_distance_m`. For each pair: distances both ways (DIC vertices to
// the simulated edges, and points every half pixel along the simulated edges to the DIC path;
// mean and maximum), initiation times and frames, and the opening profile: at each measured DIC
// vertex the simulated opening, the two blocks' displacement jump across the nearest open edge
// (interpolated along it from the blocks' own node copies at the frame) along the DIC path's
// left normal, as DIC measures it (docs/dic.md 9c).
#include <filesystem>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"

namespace kolsky::pipelines {

struct CrackComparisonOptions {
  // Shortest simulated open crack; 0: two element sizes of the scenario's mesh, as the study
  // counts cracks (docs/study.md).
  double min_length_m = 0.0;
  // A DIC crack is matched to the nearest simulated crack when its mean distance is below this.
  double match_distance_m = 2e-3;
  // Issue 22, point 5: DIC paths within 0.5 mm of the truth's open cracks (the maximum over the
  // DIC vertices), openings within 0.05 px + 10 % (every measured vertex), initiation within
  // one frame.
  double path_tolerance_m = 0.5e-3;
  double opening_tolerance_px = 0.05;
  double opening_tolerance_fraction = 0.10;
  int initiation_tolerance_frames = 1;
  // An unmatched simulated crack counts against the agreement only when some of its open edges
  // opened this much at the last frame (the DIC cannot see what is below its noise; 3 x its
  // smallest initiation jump, docs/dic.md 9c).
  double detectable_opening_px = 0.3;
  // A DIC crack with at least half of its vertices this close to a flaw's boundary or to the
  // outline is a discontinuity of the specimen's own edges (a slot's faces moving apart or
  // together, the subsets at the outline), not a crack: listed apart, not matched. Measured on
  // the coarse fracture twin (tests/pipelines/crack_comparison_test.cc): such paths lie along the
  // perpendicular and inclined flaws and the loaded ends, within 0.6 mm of them.
  double boundary_margin_m = 1.0e-3;

  bool validate(std::string* error) const;
};

struct SimulatedCrack {
  int id = 0;  // 1-based
  double length_m = 0.0;
  double formed_s = 0.0;        // initiation: a part of at least min_length_m open
  int first_frame = 0;          // first DIC frame (1-based) whose time is at or after formed_s
  double max_opening_px = 0.0;  // largest normal opening of its edges at the last DIC frame
  bool matched = false;
  // Its open edges at the last DIC frame, in image px of the reference (x0 y0 x1 y1).
  std::vector<std::array<double, 4>> segments_px;
};

struct OpeningSample {
  double s_px = 0.0;  // along the DIC path from its first vertex
  double x_px = 0.0, y_px = 0.0;
  double dic_opening_px = 0.0, dic_opening_sd_px = 0.0, dic_sliding_px = 0.0;
  double sim_opening_px = 0.0, sim_sliding_px = 0.0;
  bool within = false;  // |dic - sim| <= opening_tolerance_px + opening_tolerance_fraction |sim|
};

struct CrackPair {
  int dic_crack = 0, sim_crack = 0;  // ids
  int frame = 0;                     // DIC frame compared (1-based): the DIC crack's last
  double time_s = 0.0;
  double dic_to_sim_mean_m = 0.0, dic_to_sim_max_m = 0.0;
  double sim_to_dic_mean_m = 0.0, sim_to_dic_max_m = 0.0;
  double dic_initiation_s = 0.0, sim_initiation_s = 0.0;  // NaN: DIC never saw it open
  int dic_initiation_frame = 0, sim_first_frame = 0;      // 0: never
  std::vector<OpeningSample> profile;                     // measured vertices only
  double max_opening_error_px = 0.0;
  bool path_within = false, opening_within = false, initiation_within = false;
};

struct UnmatchedDicCrack {
  int id = 0;
  int frame = 0;
  double nearest_mean_m = 0.0;  // mean distance to the nearest simulated crack (inf: none)
  bool at_boundary = false;     // along a flaw or the outline (boundary_margin_m): not a crack
};

struct CrackComparison {
  std::string simulation_case;  // file the simulated cracks came from
  double min_length_m = 0.0;
  std::vector<double> frame_time_s;  // DIC frame times (frame 1 first)
  std::vector<SimulatedCrack> simulated;
  std::vector<CrackPair> pairs;
  std::vector<UnmatchedDicCrack> unmatched_dic;
  std::vector<int> unmatched_sim;  // ids
  bool agree = false;              // every target of CrackComparisonOptions met
  std::string message;             // why not, or "all within ..."
};

// Throws data::CaseFileError naming the file and dataset when the DIC case lacks /dic/cracks
// or frame times, or the simulation case lacks the mesh, springs' open times or a frame at a
// DIC frame's time; data::InputError for bad options.
CrackComparison compare_cracks(const data::CaseReader& dic_case,
                               const data::CaseReader& simulation_case,
                               const CrackComparisonOptions& options);

// Writes /comparison/cracks (docs/case-file.md).
void write_crack_comparison(const std::filesystem::path& case_path, const CrackComparison& c,
                            const CrackComparisonOptions& options);

}  // namespace kolsky::pipelines
