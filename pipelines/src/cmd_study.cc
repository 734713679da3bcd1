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
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "fracture_caveat.h"
#include "interface_choices.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/crack_regions.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"
#include "kolsky/solver/stress_paths.h"
#include "output_checks.h"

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

// The nine scenes of the study, in the order of the summary.
std::vector<std::string> study_scenes() {
  std::vector<std::string> names;
  for (const char* specimen : {"I", "II", "III"}) {
    for (const char* load : {"050", "100", "150"}) {
      names.push_back(std::string("specimen-") + specimen + "-" + load + "MPa");
    }
  }
  return names;
}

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

std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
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

// The scene as run: its file read and validated, the command's overrides applied. Throws
// data::InputError naming the file, line and key.
data::Scenario load_scene(const StudyArgs& a, const fs::path& file) {
  if (!fs::exists(file)) {
    throw data::InputError(file.string(), 0, "--scenarios", "the scene file does not exist");
  }
  data::Scenario s = data::load_scenario(file);
  std::vector<data::ScenarioOverride> overrides = {{"mesh.max_element_size_mm", a.element_size_mm},
                                                   {"output.end_time_us", a.end_time_us}};
  a.interfaces.append_overrides(&overrides);
  return data::override_scenario(s, overrides);
}

SceneRow run_scene(const StudyArgs& a, const std::string& scene,
                   const std::atomic<bool>* interrupt) {
  const fs::path file = fs::path(a.scenarios) / (scene + ".toml");
  data::Scenario s = load_scene(a, file);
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
  if (a.without_hole) remove_hole(file, region_options.hole, &s.specimen);
  const solver::Mesh mesh = solver::mesh_specimen(s.specimen, s.mesh);
  const solver::Model model = solver::build_model(mesh, s.material, s.mesh, s.specimen.thickness_m);
  solver::SimulationOptions opt = solver::scenario_simulation_options(s);
  opt.num_threads = a.threads;
  opt.fracture = s.material;
  // General contact of faces never joined and of broken edges (docs/fracture.md "Contact in
  // the loop", item 2) besides the broken pairs.
  opt.contact.faces = !a.no_face_contact;
  opt.interrupt = interrupt;  // Ctrl-C stops the run; its row is kept, marked interrupted
  const auto start = std::chrono::steady_clock::now();
  ProgressOptions po;
  po.stage = "study: " + scene;
  // Scenes running at once would rewrite each other's terminal line: whole lines then.
  if (a.jobs > 1) po.style = ProgressStyle::plain;
  po.unit = "us";
  po.unit_scale = 1e6;
  ProgressReporter progress(po);
  opt.progress = [&](double t, double end) { progress.update(t, end); };
  std::cerr << "study: " << scene << ": " << model.num_blocks << " blocks, " << model.num_springs()
            << " semi-springs\n";
  if (const auto note = springs_fracture_caveat(s)) {
    std::cerr << "study: " << scene << ": " << *note << '\n';
  }
  const solver::SimulationResult r = solver::simulate(model, s.bars, s.loading, opt);
  SceneRow row;
  row.scene = scene;
  row.hole = !a.without_hole;
  // A run that stopped is a row with its reason (and what it computed until then), not the end
  // of the study.
  const bool interrupted = r.termination == solver::Termination::interrupted;
  row.status = r.ok() ? "finished" : interrupted ? "interrupted" : "stopped";
  progress.finish(r.ok() ? "finished" : row.status + ": " + r.message);
  if (!r.ok()) row.message = r.message;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  row.blocks = model.num_blocks;
  row.springs = model.num_springs();
  row.steps = r.steps;
  row.element_size_mm = a.element_size_mm;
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

  const fs::path dir = fs::path(a.out) / scene;
  fs::create_directories(dir);
  solver::write_stress_paths_csv(dir / "stress_paths", series);
  const fs::path cracks_path = dir / "cracks.csv";
  std::ostringstream cracks;
  cracks << "time_us,x_mm,y_mm,mode,region\n" << std::setprecision(8);
  for (const auto& c : r.cracks) {
    cracks << c.time_s * 1e6 << ',' << c.x_m * 1e3 << ',' << c.y_m * 1e3 << ','
           << (c.mode == solver::FractureMode::shear ? "shear" : "tension") << ','
           << solver::crack_region_name(solver::crack_region(regions, {c.x_m, c.y_m})) << '\n';
  }
  data::write_file_atomically(cracks_path, cracks.str());
  if (row.open_cracks) write_open_crack_history(dir / "open_cracks.csv", regions, model, r, s, row);
  if (a.case_files) {
    const fs::path case_path = fs::path(a.out) / (scene + ".h5");
    data::CaseTransaction transaction(case_path, case_write_options(!r.ok()));
    data::write_setup(transaction, s);
    solver::write_simulation_case(transaction, mesh, model, r);
    solver::write_stress_paths_case(transaction, series);
    const data::CommitResult written = transaction.commit();
    report_commit(written);
    solver::write_simulation_xdmf(written.written_to, model, r);
  }
  return row;
}

struct Column {
  std::string name;
  std::vector<std::string> values;
};

std::vector<Column> summary_columns(const std::vector<SceneRow>& rows) {
  std::vector<Column> cols;
  auto add = [&](const std::string& name, auto value) {
    Column c{name, {}};
    for (const auto& r : rows) c.values.push_back(value(r));
    cols.push_back(std::move(c));
  };
  add("scene", [](const SceneRow& r) { return r.scene; });
  add("status", [](const SceneRow& r) { return r.status; });
  add("hole", [](const SceneRow& r) { return std::string(r.hole ? "kept" : "removed"); });
  add("peak_MPa", [](const SceneRow& r) { return num(r.peak_MPa); });
  add("element_size_mm", [](const SceneRow& r) { return num(r.element_size_mm); });
  add("end_time_us", [](const SceneRow& r) { return num(r.end_time_us); });
  add("blocks", [](const SceneRow& r) { return std::to_string(r.blocks); });
  add("semi_springs", [](const SceneRow& r) { return std::to_string(r.springs); });
  add("first_crack_us", [](const SceneRow& r) { return num(r.first_crack_us); });
  add("broken_tension_fraction",
      [](const SceneRow& r) { return num(double(r.broken_tension) / r.springs); });
  add("broken_shear_fraction",
      [](const SceneRow& r) { return num(double(r.broken_shear) / r.springs); });
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_broken",
        [k](const SceneRow& r) { return std::to_string(r.regions.total(k)); });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_crack_mm",
        [k](const SceneRow& r) { return r.lengths ? num(r.lengths->broken_m[k] * 1e3) : ""; });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_open_mm",
        [k](const SceneRow& r) { return r.lengths ? num(r.lengths->open_m[k] * 1e3) : ""; });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_open_cracks", [k](const SceneRow& r) {
      return r.open_cracks ? std::to_string(r.open_cracks->count[k]) : std::string();
    });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_longest_open_mm", [k](const SceneRow& r) {
      return r.open_cracks ? num(r.open_cracks->longest_m[k] * 1e3) : std::string();
    });
  }
  // Open cracks that link two features (a removed hole links nothing: empty cells).
  auto links = [&](const std::string& name, bool needs_hole, int solver::OpenCrackLinks::*which) {
    add("open_cracks_" + name, [=](const SceneRow& r) {
      if (!r.open_cracks || (needs_hole && !r.hole)) return std::string();
      return std::to_string(r.open_cracks->links.*which);
    });
  };
  links("perpendicular_to_hole", true, &solver::OpenCrackLinks::perpendicular_hole);
  links("hole_to_inclined", true, &solver::OpenCrackLinks::hole_inclined);
  links("flaw_to_flaw", false, &solver::OpenCrackLinks::perpendicular_inclined);
  // When each link first formed (empty: not by the end, or no hole).
  auto link_time = [&](const std::string& name, bool needs_hole,
                       double solver::OpenCrackLinkTimes::*which) {
    add(name + "_link_us", [=](const SceneRow& r) {
      if (!r.link_times || (needs_hole && !r.hole)) return std::string();
      return num((*r.link_times).*which * 1e6);  // num() leaves +infinity empty
    });
  };
  link_time("perpendicular_to_hole", true, &solver::OpenCrackLinkTimes::perpendicular_hole_s);
  link_time("hole_to_inclined", true, &solver::OpenCrackLinkTimes::hole_inclined_s);
  link_time("flaw_to_flaw", false, &solver::OpenCrackLinkTimes::perpendicular_inclined_s);
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_first_us",
        [k](const SceneRow& r) { return num(r.regions.first_time_s[k] * 1e6); });
  }
  std::vector<std::string> path_names;
  for (const auto& r : rows) {
    for (const auto& p : r.paths) {
      if (std::find(path_names.begin(), path_names.end(), p.name) == path_names.end())
        path_names.push_back(p.name);
    }
  }
  for (const auto& name : path_names) {
    auto field = [&](const std::string& suffix, auto get) {
      add(name + "_" + suffix, [=](const SceneRow& r) {
        for (const auto& p : r.paths) {
          if (p.name == name) return get(p);
        }
        return std::string();
      });
    };
    // A window without frames has no peak: empty cells.
    auto peak_fields = [&](const std::string& prefix, solver::StressPathPeak PathPeak::*which) {
      field(prefix + "principal_MPa",
            [which](const PathPeak& p) { return num((p.*which).max_principal_Pa * 1e-6); });
      field(prefix + "principal_point", [which](const PathPeak& p) {
        return (p.*which).frames > 0 ? std::to_string((p.*which).principal_point) : std::string();
      });
      field(prefix + "principal_us",
            [which](const PathPeak& p) { return num((p.*which).principal_time_s * 1e6); });
      field(prefix + "shear_MPa",
            [which](const PathPeak& p) { return num((p.*which).max_shear_Pa * 1e-6); });
      field(prefix + "shear_point", [which](const PathPeak& p) {
        return (p.*which).frames > 0 ? std::to_string((p.*which).shear_point) : std::string();
      });
      field(prefix + "shear_us",
            [which](const PathPeak& p) { return num((p.*which).shear_time_s * 1e6); });
    };
    peak_fields("peak_", &PathPeak::run);
    field("prefailure_distance_mm",
          [](const PathPeak& p) { return num(p.prefailure_distance_m * 1e3); });
    field("prefailure_end_us", [](const PathPeak& p) { return num(p.prefailure_end_s * 1e6); });
    peak_fields("prefailure_peak_", &PathPeak::prefailure);
    field("principal_point_at_first_crack", [](const PathPeak& p) {
      return p.principal_point_at_first_crack > 0 ? std::to_string(p.principal_point_at_first_crack)
                                                  : std::string();
    });
  }
  add("wall_s", [](const SceneRow& r) { return num(r.wall_s, 3); });
  return cols;
}

void write_summaries(const fs::path& out, const std::vector<SceneRow>& rows) {
  const auto cols = summary_columns(rows);
  const fs::path csv_path = out / "summary.csv";
  std::ostringstream csv;
  for (std::size_t c = 0; c < cols.size(); ++c) csv << (c ? "," : "") << cols[c].name;
  csv << '\n';
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) csv << (c ? "," : "") << cols[c].values[r];
    csv << '\n';
  }
  data::write_file_atomically(csv_path, csv.str());

  // Markdown and HTML: one column per scene (the rows are the quantities), as docs/study.md.
  const fs::path md_path = out / "summary.md";
  std::ostringstream md;
  md << "| quantity |";
  for (const auto& r : rows) md << ' ' << r.scene << " |";
  md << "\n|---|";
  for (std::size_t r = 0; r < rows.size(); ++r) md << "---|";
  md << '\n';
  for (std::size_t c = 1; c < cols.size(); ++c) {
    md << "| " << cols[c].name << " |";
    for (const auto& v : cols[c].values) md << ' ' << v << " |";
    md << '\n';
  }
  for (const auto& r : rows) {
    if (!r.message.empty()) md << "\n" << r.scene << ": " << r.message << "\n";
  }
  data::write_file_atomically(md_path, md.str());

  const fs::path html_path = out / "summary.html";
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Kolsky study</title>"
          "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
          "td,th{border:1px solid #999;padding:2px 6px;text-align:right}"
          "th:first-child,td:first-child{text-align:left}</style></head><body>\n"
          "<h1>Kolsky study: the nine scenes of PAPER.md</h1>\n"
          "<p>Regions T1-T5 and quantities: docs/study.md.</p>\n<table>\n<tr><th>quantity</th>";
  for (const auto& r : rows) html << "<th>" << r.scene << "</th>";
  html << "</tr>\n";
  for (std::size_t c = 1; c < cols.size(); ++c) {
    html << "<tr><td>" << cols[c].name << "</td>";
    for (const auto& v : cols[c].values) html << "<td>" << v << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n";
  for (const auto& r : rows) {
    if (!r.message.empty()) html << "<p>" << r.scene << ": " << r.message << "</p>\n";
  }
  html << "</body></html>\n";
  data::write_file_atomically(html_path, html.str());
}

void run_study(const StudyArgs& a) {
  check_finite_flag(a.element_size_mm, "--element-size-mm");
  check_finite_flag(a.end_time_us, "--end-time-us");
  data::check_output_folder(a.out, "--out");
  if (!(a.element_size_mm > 0.0))
    throw data::InputError("", 0, "--element-size-mm", "must be positive");
  if (!(a.end_time_us > 0.0)) throw data::InputError("", 0, "--end-time-us", "must be positive");
  if (a.threads < 1) throw data::InputError("", 0, "--threads", "must be at least 1");
  if (a.jobs < 1) throw data::InputError("", 0, "--jobs", "must be at least 1");
  std::vector<std::string> scenes = study_scenes();
  if (!a.scenes.empty()) {
    for (const auto& s : a.scenes) {
      if (std::find(scenes.begin(), scenes.end(), s) == scenes.end()) {
        throw data::InputError(
            "", 0, "--scene",
            "'" + s + "' is not one of the nine scenes (e.g. specimen-III-100MPa)");
      }
    }
    scenes = a.scenes;
  }
  fs::create_directories(a.out);
  // Ctrl-C: the running scene stops (its row is kept, status "interrupted"), the summary is
  // written with the rows so far, the remaining scenes are not started, and the exit status is
  // 130.
  const InterruptGuard interrupt;
  // Every scene file is read and checked (keys, values, overrides) before any runs: bad input
  // there stops the study before its summary is written.
  for (const auto& scene : scenes) load_scene(a, fs::path(a.scenarios) / (scene + ".toml"));
  // Scenes run on `jobs` worker threads (each simulation on `threads` OpenMP threads), taken in
  // the summary's order; a finished row is printed and the summaries rewritten with the rows
  // finished so far, in the summary's order, so the files do not depend on the job count.
  // The scenes that run at once: no more than there are (one scene keeps its terminal line).
  StudyArgs run_args = a;
  run_args.jobs = static_cast<int>(std::min<std::size_t>(a.jobs, scenes.size()));
  std::vector<std::unique_ptr<SceneRow>> done(scenes.size());
  std::mutex done_mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      if (interrupt.interrupted() || failed) return;
      const std::size_t k = next++;
      if (k >= scenes.size()) return;
      try {
        auto row = std::make_unique<SceneRow>(run_scene(run_args, scenes[k], interrupt.flag()));
        const std::lock_guard<std::mutex> lock(done_mutex);
        const SceneRow& r = *row;
        std::cout << "study: " << r.scene << ": first crack "
                  << (std::isfinite(r.first_crack_us) ? num(r.first_crack_us) + " us"
                                                      : std::string("none"))
                  << ", " << r.broken_tension << " tension + " << r.broken_shear
                  << " shear semi-springs broken, T1-T5 " << r.regions.total(0) << '/'
                  << r.regions.total(1) << '/' << r.regions.total(2) << '/' << r.regions.total(3)
                  << '/' << r.regions.total(4) << ", " << num(r.wall_s, 3) << " s wall"
                  << std::endl;
        done[k] = std::move(row);
        std::vector<SceneRow> rows;
        for (const auto& d : done) {
          if (d) rows.push_back(*d);
        }
        write_summaries(a.out, rows);  // after every scene, so a long study can be watched
      } catch (...) {
        const std::lock_guard<std::mutex> lock(done_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  const int jobs = run_args.jobs;
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  std::size_t finished = 0;
  for (const auto& d : done) finished += d ? 1 : 0;
  std::cout << "study: summary -> " << (fs::path(a.out) / "summary.csv").string() << ", "
            << (fs::path(a.out) / "summary.md").string() << ", "
            << (fs::path(a.out) / "summary.html").string() << "\n";
  if (interrupt.interrupted()) {
    exit_interrupted("study stopped after " + std::to_string(finished) + " of " +
                     std::to_string(scenes.size()) + " scenes; the summary holds their rows");
  }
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
  cmd->add_option("--threads", args->threads, "OpenMP threads per simulation (default 1)");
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
