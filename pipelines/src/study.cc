#include "kolsky/pipelines/study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "fracture_caveat.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/run/scenario_run.h"
#include "kolsky/solver/case_output.h"
#include "output_checks.h"

namespace kolsky::pipelines {

namespace fs = std::filesystem;

std::vector<std::string> study_scenes() {
  std::vector<std::string> names;
  for (const char* specimen : {"I", "II", "III"}) {
    for (const char* load : {"050", "100", "150"}) {
      names.push_back(std::string("specimen-") + specimen + "-" + load + "MPa");
    }
  }
  return names;
}

namespace {

// The pre-failure window of a path ends at the first crack within the flaw's reach
// (solver::stress_path_flaw_reach_m: for the study's paths the flaw's far face, 1.5 mm) plus one
// element size of the path: a crack at either face or at a tip of the flaw the path follows, or
// one that arrives there.
PathPeak path_peak(const solver::StressPathSeries& s, const data::StressPathSpec& spec,
                   const data::Scenario& scenario, const std::vector<solver::CrackEvent>& cracks) {
  PathPeak p;
  p.name = s.name;
  p.run = solver::stress_path_peak(s, std::numeric_limits<double>::infinity());
  p.prefailure_distance_m =
      solver::stress_path_flaw_reach_m(spec, scenario.specimen) + scenario.mesh.max_element_size_m;
  p.prefailure_end_s = solver::first_crack_near_path(s, cracks, p.prefailure_distance_m);
  p.prefailure = solver::stress_path_peak(s, p.prefailure_end_s);
  const double first_crack_s =
      cracks.empty() ? std::numeric_limits<double>::quiet_NaN() : cracks.front().time_s;
  int crack_frame = -1;
  for (int f = 0; f < s.num_frames(); ++f) {
    if (std::isfinite(first_crack_s) && s.frame_time_s[f] <= first_crack_s) crack_frame = f;
  }
  if (crack_frame >= 0) {
    double best = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < s.num_points(); ++k) {
      if (s.max_principal(crack_frame, k) > best) {
        best = s.max_principal(crack_frame, k);
        p.principal_point_at_first_crack = k + 1;
      }
    }
  }
  return p;
}

// An open crack of the summary is at least this many elements long (solver::open_cracks):
// shorter chains of fully open edges are damage, not a crack. It reaches a feature (links)
// when it ends within one element size of it.
constexpr double kOpenCrackMinElements = 2.0;
constexpr double kOpenCrackReachElements = 1.0;
struct OpenCrackScale {
  double min_length_m, link_reach_m;
};
OpenCrackScale open_crack_scale(const data::Scenario& s) {
  return {kOpenCrackMinElements * s.mesh.max_element_size_m,
          kOpenCrackReachElements * s.mesh.max_element_size_m};
}

// The scenario without the feature named `hole` (--without-hole); a scene without one is bad
// input.
void remove_hole(const fs::path& file, const std::string& hole, data::Specimen* specimen) {
  auto& flaws = specimen->flaws;
  const auto it = std::find_if(flaws.begin(), flaws.end(),
                               [&](const data::Flaw& f) { return data::flaw_name(f) == hole; });
  if (it == flaws.end()) {
    throw data::InputError(file.string(), 0, "--without-hole",
                           "the scene has no feature named '" + hole + "'");
  }
  flaws.erase(it);
}

// DIR/SCENE/open_cracks.csv: the open cracks (as the summary counts them) at every output frame
// and at the end of the run (the summary's state, a step or so after the last frame), from the
// semi-springs' open times (solver::open_crack_history).
void write_open_crack_history(const fs::path& path, const solver::CrackRegionGeometry& regions,
                              const solver::Model& model, const solver::SimulationResult& r,
                              const data::Scenario& s, const SceneRow& row) {
  std::vector<double> times_s;
  for (const auto& f : r.frames) times_s.push_back(f.time_s);
  if (times_s.empty() || times_s.back() < r.end_time_s) times_s.push_back(r.end_time_s);
  const OpenCrackScale scale = open_crack_scale(s);
  const auto history = solver::open_crack_history(regions, model, r.spring_open_time_s, times_s,
                                                  scale.min_length_m, scale.link_reach_m);
  const fs::path out_path = path;
  std::ostringstream out;
  out << "time_us";
  for (const char* what : {"_open_cracks", "_open_mm"}) {
    for (int k = 0; k < solver::kNumCrackRegions; ++k) {
      out << ',' << solver::crack_region_name(k) << what;
    }
  }
  out << ",open_cracks_perpendicular_to_hole,open_cracks_hole_to_inclined,"
         "open_cracks_flaw_to_flaw\n"
      << std::setprecision(8);
  for (std::size_t f = 0; f < history.size(); ++f) {
    const solver::OpenCracks& c = history[f];
    out << times_s[f] * 1e6;
    for (const int n : c.count) out << ',' << n;
    for (const double l : c.open_length_m) out << ',' << l * 1e3;
    // A removed hole links nothing: empty cells, as in the summary.
    const auto hole_link = [&](int n) { return row.hole ? std::to_string(n) : std::string(); };
    out << ',' << hole_link(c.links.perpendicular_hole) << ',' << hole_link(c.links.hole_inclined)
        << ',' << c.links.perpendicular_inclined << '\n';
  }
  data::write_file_atomically(out_path, out.str());
}

// The scene as run: its file read and validated, the study's overrides applied. Throws
// data::InputError naming the file, line and key.
data::Scenario load_scene(const StudyOptions& o, const fs::path& file) {
  if (!fs::exists(file)) {
    throw data::InputError(file.string(), 0, "--scenarios", "the scene file does not exist");
  }
  data::Scenario s = data::load_scenario(file);
  std::vector<data::ScenarioOverride> overrides = {
      {"mesh.max_element_size_mm", o.element_size_m * 1e3},
      {"output.end_time_us", o.end_time_s * 1e6}};
  overrides.insert(overrides.end(), o.overrides.begin(), o.overrides.end());
  return data::override_scenario(s, overrides);
}

SceneRow run_scene(const StudyOptions& o, const std::string& scene) {
  const StageCallbacks& cb = o.callbacks;
  const fs::path file = o.scenarios_dir / (scene + ".toml");
  data::Scenario s = load_scene(o, file);
  // The regions from the scene as shipped: without the hole its outline still divides them.
  const solver::CrackRegionOptions region_options;
  const solver::CrackRegionGeometry regions = [&] {
    try {
      return solver::crack_region_geometry(s.specimen, region_options);
    } catch (const data::InputError& e) {
      if (!e.file().empty()) throw;
      throw data::InputError(file.string(), 0, "", e.what());  // the scene file it came from
    }
  }();
  if (o.without_hole) remove_hole(file, region_options.hole, &s.specimen);
  const run::PreparedRun prepared = run::prepare_run(s);
  const solver::Model& model = prepared.model;
  run::RunOptions ro;
  ro.num_threads = o.threads;
  // General contact of faces never joined and of broken edges (docs/fracture.md "Contact in
  // the loop", item 2) besides the broken pairs.
  ro.fracture = true;
  ro.face_contact = o.face_contact;
  ro.interrupt = cb.interrupt;  // stops the run; its row is kept, marked interrupted
  if (cb.progress) ro.progress = [&](double t, double end) { cb.progress(scene, t, end); };
  const auto start = std::chrono::steady_clock::now();
  cb.say("study: " + scene + ": " + std::to_string(model.num_blocks) + " blocks, " +
         std::to_string(model.num_springs()) + " semi-springs");
  if (const auto note = springs_fracture_caveat(s)) cb.say("study: " + scene + ": " + *note);
  const solver::SimulationResult r = run::simulate_scenario(s, model, ro);
  SceneRow row;
  row.scene = scene;
  row.hole = !o.without_hole;
  // A run that stopped is a row with its reason (and what it computed until then), not the end
  // of the study.
  const bool interrupted = r.termination == solver::Termination::interrupted;
  row.status = r.ok() ? "finished" : interrupted ? "interrupted" : "stopped";
  if (!r.ok()) row.message = r.message;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  row.blocks = model.num_blocks;
  row.springs = model.num_springs();
  row.steps = r.steps;
  row.element_size_mm = o.element_size_m * 1e3;
  row.end_time_us = r.end_time_s * 1e6;
  row.peak_MPa = s.loading.peak_Pa * 1e-6;
  if (!r.cracks.empty()) row.first_crack_us = r.cracks.front().time_s * 1e6;
  for (const auto& c : r.cracks) {
    (c.mode == solver::FractureMode::shear ? row.broken_shear : row.broken_tension) += 1;
  }
  row.regions = solver::count_crack_regions(regions, r.cracks);
  if (static_cast<int>(r.spring_weight.size()) == model.num_springs()) {
    row.lengths = solver::crack_region_lengths(regions, model, r.cracks, r.spring_weight);
    const OpenCrackScale scale = open_crack_scale(s);
    row.open_cracks = solver::open_cracks(regions, model, r.spring_weight, scale.min_length_m,
                                          scale.link_reach_m);
    row.link_times = solver::open_crack_link_times(regions, model, r.spring_open_time_s,
                                                   scale.min_length_m, scale.link_reach_m);
  }
  const auto series = solver::scenario_stress_paths(s.stress_paths, s.specimen, model, r.frames);
  for (std::size_t i = 0; i < series.size(); ++i) {  // series[i] samples s.stress_paths[i]
    row.paths.push_back(path_peak(series[i], s.stress_paths[i], s, r.cracks));
  }

  const fs::path dir = o.out_dir / scene;
  fs::create_directories(dir);
  solver::write_stress_paths_csv(dir / "stress_paths", series);
  std::ostringstream cracks;
  cracks << "time_us,x_mm,y_mm,mode,region\n" << std::setprecision(8);
  for (const auto& c : r.cracks) {
    cracks << c.time_s * 1e6 << ',' << c.x_m * 1e3 << ',' << c.y_m * 1e3 << ','
           << (c.mode == solver::FractureMode::shear ? "shear" : "tension") << ','
           << solver::crack_region_name(solver::crack_region(regions, {c.x_m, c.y_m})) << '\n';
  }
  data::write_file_atomically(dir / "cracks.csv", cracks.str());
  if (row.open_cracks) write_open_crack_history(dir / "open_cracks.csv", regions, model, r, s, row);
  if (o.case_files) {
    const fs::path case_path = o.out_dir / (scene + ".h5");
    data::CaseTransaction transaction(case_path, case_write_options(!r.ok()));
    data::write_setup(transaction, s);
    solver::write_simulation_case(transaction, prepared.mesh, model, r);
    solver::write_stress_paths_case(transaction, series);
    const data::CommitResult written = transaction.commit();
    if (const auto note = commit_note(written)) cb.say(*note);
    solver::write_simulation_xdmf(written.written_to, model, r);
  }
  return row;
}

}  // namespace

bool StudyOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (out_dir.empty()) return fail("key '--out': the output folder is required");
  if (!(element_size_m > 0.0) || !std::isfinite(element_size_m)) {
    return fail("key '--element-size-mm': must be positive");
  }
  if (!(end_time_s > 0.0) || !std::isfinite(end_time_s))
    return fail("key '--end-time-us': must be positive");
  if (threads < 1) return fail("key '--threads': must be at least 1");
  if (jobs < 1) return fail("key '--jobs': must be at least 1");
  const std::vector<std::string> nine = study_scenes();
  for (const auto& s : scenes) {
    if (std::find(nine.begin(), nine.end(), s) == nine.end()) {
      return fail("key '--scene': '" + s +
                  "' is not one of the nine scenes (e.g. specimen-III-100MPa)");
    }
  }
  return true;
}

StudySummary study_stage(const StudyOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError(error);
  data::check_output_folder(o.out_dir, "--out");
  fs::create_directories(o.out_dir);
  // Every scene file is read and checked (keys, values, overrides) before any runs: bad input
  // there stops the study before its summary is written.
  for (const auto& scene : o.scenes) load_scene(o, o.scenarios_dir / (scene + ".toml"));
  // Scenes run on `jobs` worker threads (each simulation on `threads` OpenMP threads), taken in
  // the summary's order; no more jobs than scenes.
  const int jobs = static_cast<int>(std::min<std::size_t>(o.jobs, o.scenes.size()));
  std::vector<std::unique_ptr<SceneRow>> done(o.scenes.size());
  std::mutex done_mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr exception;
  auto rows_so_far = [&] {
    std::vector<SceneRow> rows;
    for (const auto& d : done) {
      if (d) rows.push_back(*d);
    }
    return rows;
  };
  auto worker = [&] {
    for (;;) {
      if (o.callbacks.interrupted() || failed) return;
      const std::size_t k = next++;
      if (k >= o.scenes.size()) return;
      try {
        auto row = std::make_unique<SceneRow>(run_scene(o, o.scenes[k]));
        const std::lock_guard<std::mutex> lock(done_mutex);
        const SceneRow& r = *row;
        done[k] = std::move(row);
        if (o.on_scene) o.on_scene(r, rows_so_far());
      } catch (...) {
        const std::lock_guard<std::mutex> lock(done_mutex);
        if (!exception) exception = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (exception) std::rethrow_exception(exception);
  StudySummary summary;
  summary.rows = rows_so_far();
  summary.scenes_requested = o.scenes.size();
  summary.termination =
      o.callbacks.interrupted() ? StageTermination::interrupted : StageTermination::finished;
  if (summary.termination == StageTermination::interrupted) {
    summary.message = "study stopped after " + std::to_string(summary.rows.size()) + " of " +
                      std::to_string(o.scenes.size()) + " scenes; the summary holds their rows";
  }
  return summary;
}

}  // namespace kolsky::pipelines
