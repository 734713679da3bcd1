// `kolsky study [--scenarios DIR] [--scene NAME]... [--element-size-mm X] [--end-time-us T]
//  [--threads N] [--jobs N] [--without-hole] [--case-files] --out DIR`: the study of PAPER.md
//  (docs/study.md).
// Runs the nine scenes specimen-{I,II,III}-{050,100,150}MPa.toml with fracture on and writes
//   DIR/summary.csv, DIR/summary.md, DIR/summary.html   one row per scene
//   DIR/SCENE/cracks.csv                                every broken spring with its region
//   DIR/SCENE/open_cracks.csv                           open cracks per region at every frame
//   DIR/SCENE/stress_paths/PATH.csv                     the scene's stress paths per frame
//   DIR/SCENE.h5                                        the case file (--case-files only)
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "interface_choices.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/study.h"
#include "output_checks.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string scenarios = std::string(KOLSKY_SOURCE_DIR) + "/data/scenarios/study";
  std::vector<std::string> scenes;
  std::string out;
  double element_size_mm = 1.0;
  double end_time_us = 400.0;
  int threads = 1;
  int jobs = 2;  // scenes run at once: both cores of the 2-core reference machine
  bool case_files = false;
  InterfaceChoices interfaces;  // [mesh] choices replaced from the command line
  bool no_face_contact = false;
  bool without_hole = false;  // each scene's hole removed (its outline still divides T2-T4)
};

// One ProgressReporter per running scene ("study: SCENE"), made at its first progress call.
class SceneProgress {
 public:
  explicit SceneProgress(bool plain) : plain_(plain) {}
  void update(const std::string& scene, double t, double end) { reporter(scene).update(t, end); }
  void finish(const SceneRow& r) {
    reporter(r.scene).finish(r.status == "finished" ? "finished" : r.status + ": " + r.message);
    const std::lock_guard<std::mutex> lock(mutex_);
    reporters_.erase(r.scene);
  }

 private:
  ProgressReporter& reporter(const std::string& scene) {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = reporters_[scene];
    if (!slot) {
      ProgressOptions po;
      po.stage = "study: " + scene;
      // Scenes running at once would rewrite each other's terminal line: whole lines then.
      if (plain_) po.style = ProgressStyle::plain;
      po.unit = "us";
      po.unit_scale = 1e6;
      slot = std::make_unique<ProgressReporter>(po);
    }
    return *slot;
  }
  bool plain_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<ProgressReporter>> reporters_;
};

void run_study(const StudyArgs& a) {
  check_finite_flag(a.element_size_mm, "--element-size-mm");
  check_finite_flag(a.end_time_us, "--end-time-us");
  data::check_output_folder(a.out, "--out");
  StudyOptions o;
  o.scenarios_dir = a.scenarios;
  if (!a.scenes.empty()) o.scenes = a.scenes;
  o.out_dir = a.out;
  o.element_size_m = a.element_size_mm * 1e-3;
  o.end_time_s = a.end_time_us * 1e-6;
  a.interfaces.append_overrides(&o.overrides);
  o.threads = a.threads;
  o.jobs = a.jobs;
  o.case_files = a.case_files;
  o.face_contact = !a.no_face_contact;
  o.without_hole = a.without_hole;
  std::string error;
  if (!o.validate(&error)) throw data::InputError(error);
  // Ctrl-C: the running scene stops (its row is kept, status "interrupted"), the summary is
  // written with the rows so far, the remaining scenes are not started, and the exit status is
  // 130.
  const InterruptGuard interrupt;
  // The scenes that run at once: no more than there are (one scene keeps its terminal line).
  SceneProgress progress(std::min<std::size_t>(a.jobs, o.scenes.size()) > 1);
  o.callbacks.interrupt = interrupt.flag();
  o.callbacks.notice = [](const std::string& line) { std::cerr << line << "\n"; };
  o.callbacks.progress = [&](const std::string& scene, double t, double end) {
    progress.update(scene, t, end);
  };
  // A finished row is printed and the summaries rewritten with the rows finished so far, in the
  // summary's order, so the files do not depend on the job count.
  o.on_scene = [&](const SceneRow& r, const std::vector<SceneRow>& rows) {
    progress.finish(r);
    std::cout << "study: " << r.scene << ": " << describe_scene_row(r) << std::endl;
    write_study_summaries(a.out, rows);  // after every scene, so a long study can be watched
  };
  const StudySummary summary = study_stage(o);
  std::cout << "study: summary -> " << (fs::path(a.out) / "summary.csv").string() << ", "
            << (fs::path(a.out) / "summary.md").string() << ", "
            << (fs::path(a.out) / "summary.html").string() << "\n";
  if (summary.termination == StageTermination::interrupted) exit_interrupted(summary.message);
}

}  // namespace

void add_study_command(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  auto* cmd = app.add_subcommand(
      "study", "Run the study's nine scenes with fracture and summarise them (docs/study.md)");
  cmd->add_option("--out", args->out, "Output folder (summary.csv/.md/.html, one folder per scene)")
      ->required();
  cmd->add_option("--scenarios", args->scenarios,
                  "Folder with specimen-{I,II,III}-{050,100,150}MPa.toml (default: the shipped "
                  "data/scenarios/study)");
  cmd->add_option("--scene", args->scenes,
                  "Run only this scene (repeatable), e.g. specimen-III-100MPa");
  cmd->add_option("--element-size-mm", args->element_size_mm, "Element size (mm), default 1");
  cmd->add_option("--end-time-us", args->end_time_us, "End time (us), default 400");
  add_threads_option(cmd, &args->threads, "OpenMP threads per simulation (default 1)");
  cmd->add_option("--jobs", args->jobs,
                  "Scenes run at once, each on --threads threads (default 2: on a 2-core "
                  "machine that uses both cores better than --threads 2, docs/study.md; the "
                  "summary does not depend on it)");
  args->interfaces.add_options(cmd, "the scenarios'");
  cmd->add_flag("--no-face-contact", args->no_face_contact,
                "Contact of broken pairs only: no node-to-face contact of flaw faces, the outline "
                "and broken edges (on by default)");
  cmd->add_flag("--without-hole", args->without_hole,
                "Remove each scene's hole (PAPER.md: the hole shields the flaws); its outline "
                "still divides the regions T2-T4 (docs/study.md \"The hole's shielding\")");
  cmd->add_flag("--case-files", args->case_files,
                "Also write one case file per scene (large: every frame of the run)");
  cmd->callback([args] { run_study(*args); });
}

}  // namespace kolsky::pipelines
