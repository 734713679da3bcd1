#pragma once
// The study stage (`kolsky study`, docs/study.md): scenes of PAPER.md run with fracture, each to
// one row of figures (first crack, broken and open semi-springs per region T1-T5, links, stress
// path peaks), with its per-scene files:
//   OUT/SCENE/cracks.csv, OUT/SCENE/open_cracks.csv, OUT/SCENE/stress_paths/PATH.csv, and with
//   case_files OUT/SCENE.h5 (/setup, /simulation, /simulation/stress_paths) and its XDMF.
// The summary tables (OUT/summary.csv, .md, .html) are written apart, by write_study_summaries.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/stage.h"
#include "kolsky/solver/crack_regions.h"
#include "kolsky/solver/stress_paths.h"

namespace kolsky::pipelines {

// The nine scenes of the study, specimen-{I,II,III}-{050,100,150}MPa, in the order of the
// summary.
std::vector<std::string> study_scenes();

// One path's peaks over the whole run and over its pre-failure window (docs/study.md "Stress
// paths before failure"), and the point of the profile's maximum in the last frame before the
// first crack in the disc.
struct PathPeak {
  std::string name;
  solver::StressPathPeak run;              // all frames
  double prefailure_distance_m = 0.0;      // a crack this close to the path ends the window
  double prefailure_end_s = 0.0;           // first such crack; +inf: none, the window is the run
  solver::StressPathPeak prefailure;       // frames before prefailure_end_s
  int principal_point_at_first_crack = 0;  // 0: no crack
};

struct SceneRow {
  std::string scene;
  std::string status, message;
  bool hole = true;  // false: run without the hole (--without-hole)
  int blocks = 0, springs = 0, steps = 0;
  double element_size_mm = 0.0, end_time_us = 0.0, peak_MPa = 0.0, wall_s = 0.0;
  double first_crack_us = std::numeric_limits<double>::quiet_NaN();
  int broken_tension = 0, broken_shear = 0;
  solver::CrackRegionCounts regions;
  std::optional<solver::CrackRegionLengths> lengths;     // none when the run stopped before a step
  std::optional<solver::OpenCracks> open_cracks;         // likewise
  std::optional<solver::OpenCrackLinkTimes> link_times;  // likewise
  std::vector<PathPeak> paths;
};

struct StudyOptions {
  std::filesystem::path scenarios_dir;               // holds SCENE.toml for every scene
  std::vector<std::string> scenes = study_scenes();  // each one of study_scenes()
  std::filesystem::path out_dir;                     // required (--out); created
  double element_size_m = 1e-3;                      // replaces mesh.max_element_size_mm
  double end_time_s = 400e-6;                        // replaces output.end_time_us
  // Further overrides of every scene (the [mesh] interface choices), after those two.
  std::vector<data::ScenarioOverride> overrides;
  int threads = 1;  // OpenMP threads per simulation
  int jobs = 2;     // scenes run at once, each on its own thread; rows do not depend on it
  bool case_files = false;
  bool face_contact = true;   // node-to-face contact besides the broken pairs
  bool without_hole = false;  // each scene's hole removed (its outline still divides T2-T4)
  // Progress: phase = the scene's name, simulated seconds; called from the scene's job thread.
  // Notices likewise. The interrupt flag stops the running scenes (kept as rows with status
  // "interrupted") and starts no other.
  StageCallbacks callbacks;
  // After each scene, under the stage's lock (one call at a time): its row, and the rows done
  // so far in the summary's order (for rewriting the summaries as the study goes).
  std::function<void(const SceneRow& row, const std::vector<SceneRow>& rows_so_far)> on_scene;

  bool validate(std::string* error) const;
};

struct StudySummary {
  StageTermination termination = StageTermination::failed;
  std::string message;
  std::vector<SceneRow> rows;  // the scenes done, in the summary's order
  std::size_t scenes_requested = 0;
};

// Every scene file is read and checked before any runs (data::InputError naming the file, line
// and key). A scene whose run stops (unstable, interrupted) is a row with its status, not the
// end of the study; an exception in one scene ends the study and is rethrown.
StudySummary study_stage(const StudyOptions& options);

// The row in one line: first crack, broken semi-springs by mode and region, wall time.
std::string describe_scene_row(const SceneRow& row);

// OUT/summary.csv (one row per scene), OUT/summary.md and OUT/summary.html (one column per
// scene), each written atomically.
void write_study_summaries(const std::filesystem::path& out_dir, const std::vector<SceneRow>& rows);

}  // namespace kolsky::pipelines
