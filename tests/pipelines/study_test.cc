// `kolsky study` on one scene at a coarse size and a short time: the summary's structure
// (CSV, markdown, HTML, per-scene crack and path files) and its physical sanity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kolsky/data/case_file.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

std::vector<std::map<std::string, std::string>> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

constexpr double kEndTimeUs = 60.0;
constexpr int kPathPoints = 11;
// A step at 3 mm is below the intact shared-nodes limit 0.62 h / c = 0.51 us (c = 3683 m/s).
constexpr double kOneStepAt3mmUs = 0.6;
// With fracture on the shared-nodes step is about 10 times the springs step (docs/solver.md:
// 0.375 against 0.034 h / c at 1 mm; 87.4 against 9.15 ns for this test's 3 mm scene, measured
// 2026-12-14): a run in shared nodes steps at least this many times longer.
constexpr double kSharedOverSpringsStepAtLeast = 5.0;

const std::vector<std::string>& nine_scenes() {
  static const std::vector<std::string> scenes = [] {
    std::vector<std::string> v;
    for (const char* specimen : {"I", "II", "III"}) {
      for (const char* load : {"050", "100", "150"}) {
        v.push_back(std::string("specimen-") + specimen + "-" + load + "MPa");
      }
    }
    return v;
  }();
  return scenes;
}

// The study paths follow their flaw 1 mm from its axis; the slot is 1 mm wide: the far face is
// 1.5 mm from the path (docs/study.md "Stress paths before failure").
constexpr double kFlawReachMm = 1.5;
constexpr double kElementSizeMm = 3.0;  // the coarse scene below

double distance_to_polyline(const std::vector<std::pair<double, double>>& pts, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double ax = pts[i].first, ay = pts[i].second;
    const double ex = pts[i + 1].first - ax, ey = pts[i + 1].second - ay;
    const double w = std::clamp(((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    best = std::min(best, std::hypot(x - ax - w * ex, y - ay - w * ey));
  }
  return best;
}

// The value of `key` in a case file's /setup/resolved table, and where it came from.
std::pair<std::string, std::string> resolved_value(const std::filesystem::path& case_path,
                                                   const std::string& key) {
  const data::CaseReader reader(case_path);
  const auto keys = reader.read_strings("/setup/resolved/key");
  const auto values = reader.read_strings("/setup/resolved/file_value");
  const auto sources = reader.read_strings("/setup/resolved/source");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) return {values[i], sources[i]};
  }
  ADD_FAILURE() << key << " not in /setup/resolved of " << case_path;
  return {};
}

double time_step_s(const std::filesystem::path& case_path) {
  return data::CaseReader(case_path).attribute_double("/simulation", "time_step_s");
}

TEST(Study, OneCoarseSceneGivesAStructuredAndSaneSummary) {
  kolsky::testing::ScratchDir dir("study");
  const auto result = kolsky::testing::run_kolsky(
      "study --scene specimen-III-150MPa --element-size-mm 3 --end-time-us 60 --out " +
      dir.path().string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* f : {"summary.csv", "summary.md", "summary.html"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const auto rows = read_csv(dir / "summary.csv");
  ASSERT_EQ(rows.size(), 1u);
  const auto& r = rows[0];
  EXPECT_EQ(r.at("scene"), "specimen-III-150MPa");
  EXPECT_EQ(r.at("status"), "finished");
  EXPECT_DOUBLE_EQ(std::stod(r.at("peak_MPa")), 150.0);
  // The run ends at the first step at or past the end time: within one step of it.
  EXPECT_GE(std::stod(r.at("end_time_us")), kEndTimeUs);
  EXPECT_LT(std::stod(r.at("end_time_us")), kEndTimeUs + kOneStepAt3mmUs);
  const double springs = std::stod(r.at("semi_springs"));
  const double ft = std::stod(r.at("broken_tension_fraction"));
  const double fs = std::stod(r.at("broken_shear_fraction"));
  EXPECT_GE(ft, 0.0);
  EXPECT_GE(fs, 0.0);
  EXPECT_LE(ft + fs, 1.0);
  // At 150 MPa the specimen cracks within 60 us (PAPER.md). That tensile cracking dominates is
  // the test below.
  ASSERT_FALSE(r.at("first_crack_us").empty());
  const double first = std::stod(r.at("first_crack_us"));
  EXPECT_GT(first, 0.0);
  EXPECT_LE(first, kEndTimeUs);
  // Every broken spring is in exactly one region, and in cracks.csv with its region.
  double in_regions = 0.0, earliest = 1e9;
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    in_regions += std::stod(r.at(std::string(t) + "_broken"));
    const std::string first_t = r.at(std::string(t) + "_first_us");
    if (!first_t.empty()) earliest = std::min(earliest, std::stod(first_t));
  }
  EXPECT_NEAR(in_regions, std::round((ft + fs) * springs), 1.0);
  EXPECT_NEAR(earliest, first, 1e-3);
  // Crack lengths: a broken semi-spring is half an edge of at most the 3 mm element size; the
  // fully open part is part of the cracked length.
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    SCOPED_TRACE(t);
    const double broken = std::stod(r.at(std::string(t) + "_broken"));
    const double crack_mm = std::stod(r.at(std::string(t) + "_crack_mm"));
    const double open_mm = std::stod(r.at(std::string(t) + "_open_mm"));
    EXPECT_GE(open_mm, 0.0);
    EXPECT_LE(open_mm, crack_mm * (1.0 + 1e-3));  // summary printed with 4 digits
    if (broken == 0.0) {
      EXPECT_EQ(crack_mm, 0.0);
    } else {
      EXPECT_GT(crack_mm / broken, 0.05);
      EXPECT_LT(crack_mm / broken, 3.0);
    }
  }
  // Open cracks: a count, and the longest one at least two 3 mm elements long; no crack longer
  // than all the fully open length there is.
  double all_open_mm = 0.0;
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    all_open_mm += std::stod(r.at(std::string(t) + "_open_mm"));
  }
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    SCOPED_TRACE(t);
    const int count = std::stoi(r.at(std::string(t) + "_open_cracks"));
    const double longest_mm = std::stod(r.at(std::string(t) + "_longest_open_mm"));
    EXPECT_GE(count, 0);
    if (count == 0) {
      EXPECT_EQ(longest_mm, 0.0);
    } else {
      EXPECT_GE(longest_mm, 6.0 * (1.0 - 1e-3));
      EXPECT_LE(longest_mm, all_open_mm * (1.0 + 1e-3));
    }
  }
  // Links: each counts open cracks, so no more of them than there are.
  EXPECT_EQ(r.at("hole"), "kept");
  int all_open_cracks = 0;
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    all_open_cracks += std::stoi(r.at(std::string(t) + "_open_cracks"));
  }
  // A link counted at the end has the time it formed, after the first crack; one not counted has
  // none.
  for (const char* link : {"perpendicular_to_hole", "hole_to_inclined", "flaw_to_flaw"}) {
    SCOPED_TRACE(link);
    const int n = std::stoi(r.at(std::string("open_cracks_") + link));
    EXPECT_GE(n, 0);
    EXPECT_LE(n, all_open_cracks);
    const std::string formed = r.at(std::string(link) + "_link_us");
    EXPECT_EQ(formed.empty(), n == 0) << formed;
    if (!formed.empty()) {
      EXPECT_GE(std::stod(formed), first);
      EXPECT_LE(std::stod(formed), std::stod(r.at("end_time_us")));
    }
  }
  // The open-crack history: one row per frame in time order and one at the end of the run, open
  // lengths never falling, the last row the summary's.
  const auto history = read_csv(dir / "specimen-III-150MPa" / "open_cracks.csv");
  ASSERT_FALSE(history.empty());
  for (std::size_t f = 1; f < history.size(); ++f) {
    EXPECT_GT(std::stod(history[f].at("time_us")), std::stod(history[f - 1].at("time_us")));
    for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
      EXPECT_GE(std::stod(history[f].at(std::string(t) + "_open_mm")),
                std::stod(history[f - 1].at(std::string(t) + "_open_mm")))
          << t << " at row " << f;
    }
  }
  const auto& final_row = history.back();
  EXPECT_NEAR(std::stod(final_row.at("time_us")), std::stod(r.at("end_time_us")),
              1e-3 * std::stod(r.at("end_time_us")));  // the summary prints 4 digits
  for (const char* t : {"T1", "T2", "T3", "T4", "T5"}) {
    EXPECT_EQ(final_row.at(std::string(t) + "_open_cracks"), r.at(std::string(t) + "_open_cracks"))
        << t;
  }
  for (const char* link : {"perpendicular_to_hole", "hole_to_inclined", "flaw_to_flaw"}) {
    const std::string column = std::string("open_cracks_") + link;
    EXPECT_EQ(final_row.at(column), r.at(column)) << link;
  }
  const auto cracks = read_csv(dir / "specimen-III-150MPa" / "cracks.csv");
  EXPECT_NEAR(static_cast<double>(cracks.size()), in_regions, 0.5);
  // Both study paths: the peaks sit at one of the 11 points, and the path CSVs agree.
  for (const char* path : {"perpendicular_flaw", "inclined_flaw"}) {
    SCOPED_TRACE(path);
    const std::string p(path);
    const int point = std::stoi(r.at(p + "_peak_principal_point"));
    EXPECT_GE(point, 1);
    EXPECT_LE(point, kPathPoints);
    EXPECT_GT(std::stod(r.at(p + "_peak_principal_MPa")), 0.0);
    EXPECT_GT(std::stod(r.at(p + "_peak_shear_MPa")), 0.0);
    EXPECT_LE(std::stod(r.at(p + "_peak_principal_us")), kEndTimeUs);
    const auto samples = read_csv(dir / "specimen-III-150MPa" / "stress_paths" / (p + ".csv"));
    ASSERT_FALSE(samples.empty());
    EXPECT_EQ(samples.size() % kPathPoints, 0u);
    double peak = -1e300;
    for (const auto& s : samples) peak = std::max(peak, std::stod(s.at("max_principal_MPa")));
    EXPECT_NEAR(peak, std::stod(r.at(p + "_peak_principal_MPa")),
                1e-3 * std::abs(peak));  // summary printed with 4 digits

    // The pre-failure window, recomputed from the written files: it ends at the first crack in
    // cracks.csv within the flaw's reach plus one element of the polyline through the path's
    // points, and its peaks are the largest samples of the frames before that.
    const double distance_mm = std::stod(r.at(p + "_prefailure_distance_mm"));
    EXPECT_NEAR(distance_mm, kFlawReachMm + kElementSizeMm, 1e-9);
    std::vector<std::pair<double, double>> polyline;  // mm, the points of the first frame
    for (const auto& sample : samples) {
      if (sample.at("time_s") != samples.front().at("time_s")) break;
      polyline.push_back({std::stod(sample.at("x_mm")), std::stod(sample.at("y_mm"))});
    }
    ASSERT_EQ(polyline.size(), static_cast<std::size_t>(kPathPoints));
    double end_us = std::numeric_limits<double>::infinity();
    for (const auto& c : cracks) {
      const double d =
          distance_to_polyline(polyline, std::stod(c.at("x_mm")), std::stod(c.at("y_mm")));
      if (d <= distance_mm) end_us = std::min(end_us, std::stod(c.at("time_us")));
    }
    if (std::isfinite(end_us)) {
      EXPECT_NEAR(std::stod(r.at(p + "_prefailure_end_us")), end_us, 1e-3 * end_us);
    } else {
      EXPECT_EQ(r.at(p + "_prefailure_end_us"), "");  // no crack there: the window is the run
    }
    double pre_principal = -1e300, pre_shear = -1e300, pre_principal_us = 0.0;
    int pre_principal_point = 0, pre_shear_point = 0;
    for (const auto& sample : samples) {
      const double t_us = std::stod(sample.at("time_s")) * 1e6;
      if (!(t_us < end_us)) continue;
      const double principal = std::stod(sample.at("max_principal_MPa"));
      const double shear = std::stod(sample.at("max_shear_MPa"));
      if (principal > pre_principal) {
        pre_principal = principal;
        pre_principal_point = std::stoi(sample.at("point"));
        pre_principal_us = t_us;
      }
      if (shear > pre_shear) {
        pre_shear = shear;
        pre_shear_point = std::stoi(sample.at("point"));
      }
    }
    ASSERT_GT(pre_principal_point, 0) << "no frame before the window's end";
    EXPECT_NEAR(std::stod(r.at(p + "_prefailure_peak_principal_MPa")), pre_principal,
                1e-3 * std::abs(pre_principal));
    EXPECT_EQ(std::stoi(r.at(p + "_prefailure_peak_principal_point")), pre_principal_point);
    EXPECT_NEAR(std::stod(r.at(p + "_prefailure_peak_principal_us")), pre_principal_us, 1e-6);
    EXPECT_NEAR(std::stod(r.at(p + "_prefailure_peak_shear_MPa")), pre_shear,
                1e-3 * std::abs(pre_shear));
    EXPECT_EQ(std::stoi(r.at(p + "_prefailure_peak_shear_point")), pre_shear_point);
    EXPECT_LE(pre_principal, peak);  // a window of the run
  }
}

// Failed (disabled) while face contact blew the scene up (42 % tension, 58 % shear breaks);
// tension dominates since the face-contact fix (docs/study.md, docs/fracture.md). Both interface
// treatments (`--intact-interfaces`: the 400 us study of docs/study.md runs shared nodes).
TEST(Study, TensileCrackingDominatesAsInThePaper) {
  for (const std::string mode : {"springs", "shared_nodes"}) {
    kolsky::testing::ScratchDir dir("study-tension-" + mode);
    const auto result = kolsky::testing::run_kolsky(
        "study --scene specimen-III-150MPa --element-size-mm 3 --end-time-us 60 "
        "--intact-interfaces " +
        mode + " --out " + dir.path().string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const auto rows = read_csv(dir / "summary.csv");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].at("status"), "finished") << mode;
    EXPECT_GT(std::stod(rows[0].at("broken_tension_fraction")),
              std::stod(rows[0].at("broken_shear_fraction")))
        << mode;
  }
  kolsky::testing::ScratchDir dir("study-bad-mode");
  const auto bad = kolsky::testing::run_kolsky(
      "study --scene specimen-III-150MPa --intact-interfaces glued --out " + dir.path().string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--intact-interfaces"), std::string::npos) << bad.output;
}

// Issue 5: each scene runs with one command from the shipped scenarios, in the mode that meets
// the stable-step bar. The nine scene files select shared nodes; the specimen files they build
// on (and that the demo and the tradeoff chart run) keep the default, springs.
TEST(Study, ShippedSceneScenariosSelectSharedNodesAndTheSpecimenFilesSprings) {
  const auto dir = kolsky::testing::scenario_dir() / "study";
  for (const auto& scene : nine_scenes()) {
    EXPECT_EQ(data::load_scenario(dir / (scene + ".toml")).intact_interfaces,
              data::IntactInterfaces::shared_nodes)
        << scene;
  }
  for (const char* base : {"specimen-I.toml", "specimen-II.toml", "specimen-III.toml"}) {
    EXPECT_EQ(data::load_scenario(dir / base).intact_interfaces, data::IntactInterfaces::springs)
        << base;
  }
}

// `kolsky study` and `kolsky simulate --fracture` on a shipped scene run shared nodes with no
// flag (stored in /setup, and the solver steps at the shared-nodes step); `--intact-interfaces
// springs` overrides it on both commands.
TEST(Study, ShippedScenesRunSharedNodesWithoutAFlagAndTheFlagOverrides) {
  kolsky::testing::ScratchDir dir("study-shipped-mode");
  const std::string scene = "specimen-III-100MPa";
  const std::string common = " --element-size-mm 3 --end-time-us 5";
  double study_step[2] = {0.0, 0.0}, simulate_step[2] = {0.0, 0.0};
  for (int flag = 0; flag < 2; ++flag) {
    SCOPED_TRACE(flag ? "--intact-interfaces springs" : "no flag");
    const std::string mode_flag = flag ? " --intact-interfaces springs" : "";
    const auto out = dir / ("study-" + std::to_string(flag));
    const auto study = kolsky::testing::run_kolsky(
        "study --scene " + scene + common + " --case-files" + mode_flag + " --out " + out.string());
    ASSERT_EQ(study.exit_code, 0) << study.output;
    // The springs mode's fracture note (pipelines/src/fracture_caveat.h) is for brittle modes:
    // the shipped scenes give both fracture energies, so neither mode gets it.
    EXPECT_EQ(study.output.find("Rayleigh wave"), std::string::npos) << study.output;
    const auto case_path = out / (scene + ".h5");
    const std::string study_mode = resolved_value(case_path, "mesh.intact_interfaces").first;
    EXPECT_EQ(study_mode, flag ? "springs" : "shared_nodes");
    study_step[flag] = time_step_s(case_path);

    const auto sim_path = dir / ("simulate-" + std::to_string(flag) + ".h5");
    const auto simulate = kolsky::testing::run_kolsky(
        "simulate " + (kolsky::testing::scenario_dir() / "study" / (scene + ".toml")).string() +
        " --fracture" + common + mode_flag + " --out " + sim_path.string());
    ASSERT_EQ(simulate.exit_code, 0) << simulate.output;
    EXPECT_EQ(simulate.output.find("Rayleigh wave"), std::string::npos) << simulate.output;
    EXPECT_EQ(resolved_value(sim_path, "mesh.intact_interfaces").first,
              flag ? "springs" : "shared_nodes");
    simulate_step[flag] = time_step_s(sim_path);
  }
  EXPECT_GT(study_step[0], kSharedOverSpringsStepAtLeast * study_step[1])
      << study_step[0] << " s against " << study_step[1] << " s";
  EXPECT_GT(simulate_step[0], kSharedOverSpringsStepAtLeast * simulate_step[1])
      << simulate_step[0] << " s against " << simulate_step[1] << " s";
}

// Blocks of a case file's mesh whose centroid lies inside Specimen III's hole (the ellipse
// of 10 x 6 mm axes at the origin).
int blocks_inside_the_hole(const std::filesystem::path& case_path) {
  const data::CaseReader reader(case_path);
  const auto nodes = reader.read_matrix("/simulation/mesh/nodes");
  const auto triangles = reader.read_int_matrix("/simulation/mesh/triangles");
  int inside = 0;
  for (Eigen::Index b = 0; b < triangles.rows(); ++b) {
    double x = 0.0, y = 0.0;
    for (int j = 0; j < 3; ++j) {
      x += nodes(triangles(b, j), 0) / 3.0;
      y += nodes(triangles(b, j), 1) / 3.0;
    }
    if (std::pow(x / 5e-3, 2) + std::pow(y / 3e-3, 2) < 1.0) ++inside;
  }
  return inside;
}

// The case file's final spring state: open times finite exactly where the weight is 0, and
// within the run. Returns how many semi-springs opened fully.
int check_open_times_in_case_file(const std::filesystem::path& case_path) {
  const data::CaseReader reader(case_path);
  const auto weight = reader.read_vector("/simulation/springs/weight");
  const auto open_time = reader.read_vector("/simulation/springs/open_time");
  const double end_s = reader.attribute_double("/simulation", "end_time_s");
  EXPECT_EQ(weight.size(), open_time.size());
  int open = 0;
  for (std::size_t sp = 0; sp < weight.size() && sp < open_time.size(); ++sp) {
    EXPECT_EQ(std::isfinite(open_time[sp]), weight[sp] == 0.0) << "semi-spring " << sp;
    if (std::isfinite(open_time[sp])) {
      ++open;
      EXPECT_LE(open_time[sp], end_s) << "semi-spring " << sp;
    }
  }
  return open;
}

// --without-hole meshes the hole's area, marks the row and leaves the links to the hole empty;
// the regions keep the hole's outline. The whole 400 us at 3 mm (0.4 s a run), so that links
// form: a link counted at the end has the time it formed, one not counted has none.
TEST(Study, WithoutHoleMeshesTheHoleAndLeavesItsLinksEmpty) {
  std::map<std::string, std::map<std::string, std::string>> rows;
  std::map<std::string, int> inside;
  for (const std::string flag : {"", " --without-hole"}) {
    const std::string key = flag.empty() ? "kept" : "removed";
    SCOPED_TRACE(key);
    kolsky::testing::ScratchDir dir("study-hole-" + key);
    const auto result = kolsky::testing::run_kolsky(
        "study --scene specimen-III-150MPa --element-size-mm 3 --end-time-us 400 --case-files" +
        flag + " --out " + dir.path().string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const auto summary = read_csv(dir / "summary.csv");
    ASSERT_EQ(summary.size(), 1u);
    rows[key] = summary[0];
    inside[key] = blocks_inside_the_hole(dir / "specimen-III-150MPa.h5");
    EXPECT_GT(check_open_times_in_case_file(dir / "specimen-III-150MPa.h5"), 0);
  }
  const auto& kept = rows.at("kept");
  const auto& removed = rows.at("removed");
  EXPECT_EQ(kept.at("hole"), "kept");
  EXPECT_EQ(removed.at("hole"), "removed");
  EXPECT_EQ(inside.at("kept"), 0);
  // 47 mm^2 of 3 mm elements (at most 3.9 mm^2 each).
  EXPECT_GE(inside.at("removed"), 12);
  for (const char* link : {"perpendicular_to_hole", "hole_to_inclined"}) {
    EXPECT_EQ(removed.at(std::string("open_cracks_") + link), "") << link;
    EXPECT_EQ(removed.at(std::string(link) + "_link_us"), "") << link;
  }
  int links = 0;
  for (const auto* row : {&kept, &removed}) {
    for (const char* link : {"perpendicular_to_hole", "hole_to_inclined", "flaw_to_flaw"}) {
      const std::string count = row->at(std::string("open_cracks_") + link);
      if (row == &removed && std::string(link) != "flaw_to_flaw") continue;
      ASSERT_NE(count, "") << link;
      const std::string formed = row->at(std::string(link) + "_link_us");
      EXPECT_EQ(formed.empty(), std::stoi(count) == 0) << link << ": " << formed;
      if (!formed.empty()) {
        EXPECT_GE(std::stod(formed), std::stod(row->at("first_crack_us"))) << link;
        EXPECT_LE(std::stod(formed), std::stod(row->at("end_time_us"))) << link;
      }
      links += std::stoi(count);
    }
  }
  EXPECT_GT(links, 0) << "no link formed: the link checks above check nothing";
}

// --jobs runs scenes at once (worker threads, each simulation on its own): the summary is the
// same as one after the other, apart from the wall times, rows in the summary's order.
TEST(Study, JobsRunScenesAtOnceAndGiveTheSameSummary) {
  std::vector<std::vector<std::map<std::string, std::string>>> summaries;
  for (const int jobs : {1, 2}) {
    kolsky::testing::ScratchDir dir("study-jobs-" + std::to_string(jobs));
    const auto result = kolsky::testing::run_kolsky(
        "study --scene specimen-III-150MPa --scene specimen-I-150MPa --scene specimen-II-150MPa "
        "--element-size-mm 3 --end-time-us 40 --jobs " +
        std::to_string(jobs) + " --out " + dir.path().string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    summaries.push_back(read_csv(dir / "summary.csv"));
  }
  ASSERT_EQ(summaries[0].size(), 3u);
  ASSERT_EQ(summaries[1].size(), 3u);
  const std::vector<std::string> order = {"specimen-III-150MPa", "specimen-I-150MPa",
                                          "specimen-II-150MPa"};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(summaries[1][k].at("scene"), order[k]);
    for (const auto& [column, value] : summaries[0][k]) {
      if (column == "wall_s") continue;
      EXPECT_EQ(summaries[1][k].at(column), value) << order[k] << " " << column;
    }
  }
  kolsky::testing::ScratchDir dir("study-jobs-0");
  const auto bad = kolsky::testing::run_kolsky("study --jobs 0 --out " + dir.path().string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--jobs"), std::string::npos) << bad.output;
}

TEST(Study, UnknownSceneExitsWithStatus2) {
  kolsky::testing::ScratchDir dir("study-bad");
  const auto result =
      kolsky::testing::run_kolsky("study --scene specimen-IV-100MPa --out " + dir.path().string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--scene"), std::string::npos) << result.output;
}

// A scene without one of the study's three features is bad input: the message names the scene
// file and the missing feature, and nothing runs.
TEST(Study, ASceneWithoutTheHoleIsRefusedNamingItsFile) {
  kolsky::testing::ScratchDir dir("study-no-hole-scene");
  const auto scenarios = dir / "scenarios";
  std::filesystem::create_directories(scenarios);
  const auto scene = scenarios / "specimen-III-100MPa.toml";
  std::ofstream(scene) << "base = \""
                       << (kolsky::testing::scenario_dir() / "study" / "granite-disc.toml").string()
                       << "\"\n"
                          "[[specimen.slot]]\nname = \"perpendicular_flaw\"\ncentre_mm = [-18, 0]\n"
                          "length_mm = 15\nwidth_mm = 1.0\nangle_deg = 90\n"
                          "[[specimen.slot]]\nname = \"inclined_flaw\"\ncentre_mm = [18, 0]\n"
                          "length_mm = 15\nwidth_mm = 1.0\nangle_deg = 60\n";
  const auto result = kolsky::testing::run_kolsky(
      "study --scenarios " + scenarios.string() +
      " --scene specimen-III-100MPa --element-size-mm 3 --end-time-us 5 --out " +
      (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(scene.string()), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("'hole'"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "specimen-III-100MPa")) << "a scene ran";
}

// Every scene file is checked before any scene runs: a bad value in the last scene stops the
// study with the file, line and key named, before the first scene has run or a summary is
// written.
TEST(Study, ABadValueInALaterSceneStopsTheStudyBeforeAnySceneRuns) {
  kolsky::testing::ScratchDir dir("study-bad-later-scene");
  const auto scenarios = dir / "scenarios";
  std::filesystem::create_directories(scenarios);
  for (const auto& entry :
       std::filesystem::directory_iterator(kolsky::testing::scenario_dir() / "study")) {
    std::filesystem::copy_file(entry.path(), scenarios / entry.path().filename());
  }
  const auto bad = scenarios / "specimen-III-150MPa.toml";
  std::string text = kolsky::testing::read_text_file(bad);
  const auto at = text.find("peak_MPa = 150");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "peak_MPa = -150");
  kolsky::testing::write_text_file(bad, text);
  const auto out = dir / "out";
  const auto result = kolsky::testing::run_kolsky(
      "study --scenarios " + scenarios.string() +
      " --scene specimen-I-050MPa --scene specimen-III-150MPa --jobs 1 --element-size-mm 5 "
      "--end-time-us 1 --out " +
      out.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("specimen-III-150MPa.toml"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("peak_MPa"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(out / "summary.csv")) << "a summary was written";
  EXPECT_FALSE(std::filesystem::exists(out / "specimen-I-050MPa")) << "a scene ran";
}

}  // namespace
}  // namespace kolsky
