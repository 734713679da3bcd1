// docs/case-file.md matches what the code writes: every documented path of a written stage
// exists, and every path in a written file is documented.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>

#include "kolsky/data/case_file.h"
#include "test_support.h"

namespace kolsky {
namespace {

// Documented paths: the first column of the tables, in backquotes, starting with '/'.
std::vector<std::string> documented_paths() {
  const std::string doc = testing::read_text_file(testing::source_dir() / "docs" / "case-file.md");
  std::vector<std::string> paths;
  std::istringstream lines(doc);
  std::string line;
  const std::regex row(R"(^\| `(/[^`]*)` \|)");
  std::smatch m;
  while (std::getline(lines, line)) {
    if (std::regex_search(line, m, row)) paths.push_back(m[1]);
  }
  return paths;
}

std::regex pattern_of(const std::string& documented) {
  std::string re;
  for (std::size_t i = 0; i < documented.size(); ++i) {
    if (documented.compare(i, 7, "{frame}") == 0) {
      re += "[0-9]{4}";
      i += 6;
    } else if (std::string("[](){}.*+?^$|\\").find(documented[i]) != std::string::npos) {
      re += std::string("\\") + documented[i];
    } else {
      re += documented[i];
    }
  }
  return std::regex(re);
}

// Checks `case_path` against the doc for the given stage groups (e.g. "/setup").
void expect_documented(const std::filesystem::path& case_path,
                       const std::set<std::string>& stages) {
  const auto documented = documented_paths();
  ASSERT_FALSE(documented.empty());
  data::CaseReader reader(case_path);
  const auto in_file = reader.list();
  auto stage_of = [](const std::string& path) {
    const auto slash = path.find('/', 1);
    return slash == std::string::npos ? path : path.substr(0, slash);
  };
  for (const auto& doc_path : documented) {
    if (stages.count(stage_of(doc_path)) == 0) continue;
    const std::regex re = pattern_of(doc_path);
    bool found = false;
    for (const auto& p : in_file) found = found || std::regex_match(p, re);
    EXPECT_TRUE(found) << doc_path << " is documented but not in " << case_path;
  }
  for (const auto& p : in_file) {
    if (stages.count(stage_of(p)) == 0 || p == stage_of(p)) continue;
    bool found = false;
    for (const auto& doc_path : documented)
      found = found || std::regex_match(p, pattern_of(doc_path));
    EXPECT_TRUE(found) << p << " is written but not documented in docs/case-file.md";
  }
}

TEST(CaseFileDoc, SetupMatchesTheDoc) {
  testing::ScratchDir dir("doc-setup");
  const auto path = dir / "case.h5";
  data::write_setup(
      path, data::load_scenario(testing::scenario_dir() / "study" / "specimen-II-100MPa.toml"));
  expect_documented(path, {"/setup"});
}

// The twin's tolerance (issue 7, elastic twin): within 2 % of the truth, and the truth within two
// reported standard deviations.
constexpr double kTwinRelativeTolerance = 0.02;
constexpr double kTwinSigmaCoverage = 2.0;
// Before the gauge-superposition fix the reflected block misfit by 12 noise levels at the
// truth; a fit within the noise ends near 1.
constexpr double kMaxFinalRmsNoiseLevels = 1.5;

// The whole chain (kolsky demo --quick, one run for both checks: it is the suite's costliest
// test) writes every stage; each path it writes is documented and each documented path is
// written; the report is produced; and the calibration stage recovers the truth of the embedded
// twin (issue 8: "the calibrated parameters come back within the twin experiment's tolerance of
// the truth"). The demo fits the specimen's Young's modulus from a start 30 % off; the truth is
// the modulus of the scenario the synthetic experiment was made from (/setup of truth.h5).
TEST(Demo, QuickRunsTheWholeChainMatchesTheDocAndRecoversTheTruth) {
  testing::ScratchDir dir("demo");
  const auto result = testing::run_kolsky("demo --quick --out " + dir.path().string());
  ASSERT_EQ(result.exit_code, 0) << result.output << testing::read_text_file(dir / "demo.log");
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "report.html"));
  EXPECT_NE(result.output.find("report.html"), std::string::npos);
  for (const char* stage : {"1/6", "2/6", "3/6", "4/6", "5/6", "6/6"}) {
    EXPECT_NE(result.output.find(std::string("[demo] ") + stage), std::string::npos) << stage;
  }
  expect_documented(dir / "case.h5",
                    {"/setup", "/experiment", "/dic", "/simulation", "/calibration"});

  const data::CaseReader reader(dir / "case.h5");
  const double truth =
      data::read_setup(data::CaseReader(dir / "truth.h5")).material.youngs_modulus_Pa;
  const auto names = reader.read_strings("/calibration/parameters/name");
  EXPECT_NE(std::find(names.begin(), names.end(), "kn_factor"), names.end());
  const auto result_values = reader.read_vector("/calibration/parameters/result");
  const auto sd = reader.read_vector("/calibration/parameters/sd");
  double value = NAN, value_sd = NAN;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "youngs_modulus") {
      value = result_values[i];
      value_sd = sd[i];
    }
  }
  ASSERT_TRUE(std::isfinite(value)) << "no youngs_modulus in /calibration";
  const double error = std::abs(value - truth);
  EXPECT_LE(error, kTwinRelativeTolerance * truth)
      << "youngs_modulus = " << value << " +- " << value_sd << " Pa, truth " << truth;
  ASSERT_TRUE(std::isfinite(value_sd) && value_sd > 0.0) << "sd = " << value_sd;
  EXPECT_LE(error, kTwinSigmaCoverage * value_sd)
      << "youngs_modulus = " << value << " +- " << value_sd << " Pa, truth " << truth;
  const auto block_names = reader.read_strings("/calibration/blocks/name");
  const auto rms_final = reader.read_vector("/calibration/blocks/rms_final");
  for (std::size_t b = 0; b < block_names.size(); ++b) {
    EXPECT_LT(rms_final[b], kMaxFinalRmsNoiseLevels) << block_names[b];
  }
}

}  // namespace
}  // namespace kolsky
