// `kolsky study` on one scene at a coarse size and a short time: the summary's structure
// (CSV, markdown, HTML, per-scene crack and path files) and its physical sanity.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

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
  EXPECT_DOUBLE_EQ(std::stod(r.at("end_time_us")), kEndTimeUs);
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

TEST(Study, UnknownSceneExitsWithStatus2) {
  kolsky::testing::ScratchDir dir("study-bad");
  const auto result =
      kolsky::testing::run_kolsky("study --scene specimen-IV-100MPa --out " + dir.path().string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--scene"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace kolsky
