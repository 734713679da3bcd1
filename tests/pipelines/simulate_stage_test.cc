// The simulate stage called from C++ (kolsky/pipelines/simulate_stage.h): the case file it
// writes, its CSV outputs against the case file, its callbacks, interruption and bad options.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/simulate_stage.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

SimulateOptions tiny(const fs::path& case_path) {
  SimulateOptions o;
  o.scenario_file = testing::scenario_dir() / "study" / "specimen-I-100MPa.toml";
  o.scenario = data::load_scenario(o.scenario_file);
  o.overrides = {{"mesh.max_element_size_mm", 3.0}, {"output.end_time_us", 12.0}};
  o.case_path = case_path;
  o.run.num_threads = 1;
  o.run.progress_interval_steps = 10;
  return o;
}

std::vector<std::vector<double>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(SimulateStage, WritesTheRunWithItsOverridesAndTheGaugesAsTheCaseFileHoldsThem) {
  testing::ScratchDir dir("simulate-stage");
  SimulateOptions o = tiny(dir / "c.h5");
  o.gauges_csv = dir / "gauges.csv";
  std::vector<std::string> notices;
  double last_done = 0.0, last_total = 0.0;
  int progress_calls = 0;
  o.callbacks.notice = [&](const std::string& line) { notices.push_back(line); };
  o.callbacks.progress = [&](const std::string& phase, double done, double total) {
    EXPECT_EQ(phase, "simulate");
    EXPECT_LE(done, total * (1 + 1e-12));
    last_done = done;
    last_total = total;
    ++progress_calls;
  };
  const SimulateSummary s = simulate_stage(o);
  ASSERT_EQ(s.termination, StageTermination::finished) << s.message;
  EXPECT_GT(progress_calls, 0);
  EXPECT_DOUBLE_EQ(last_total, 12e-6);
  EXPECT_GT(last_done, 0.0);
  ASSERT_FALSE(notices.empty());
  EXPECT_NE(notices.front().find(" blocks, "), std::string::npos) << notices.front();
  EXPECT_EQ(s.written.written_to, dir / "c.h5");
  EXPECT_TRUE(fs::exists(s.xdmf));
  EXPECT_NEAR(s.end_time_s, 12e-6, s.time_step_s);
  EXPECT_LT(s.time_step_s, s.stable_limit_s);

  const data::CaseReader reader(dir / "c.h5");
  EXPECT_EQ(reader.attribute_string("/simulation", "termination"), "finished");
  // /setup stores the scenario as run: the overrides applied.
  const data::Scenario stored = data::read_setup(reader);
  EXPECT_DOUBLE_EQ(stored.mesh.max_element_size_m, 3e-3);
  EXPECT_DOUBLE_EQ(stored.output.end_time_s, 12e-6);
  // The CSV and the case file hold the same gauge records (written apart from each other).
  const auto time = reader.read_vector("/simulation/gauges/time");
  const auto transmitted = reader.read_vector("/simulation/gauges/transmitted");
  const auto rows = read_csv(o.gauges_csv);
  ASSERT_EQ(rows.size(), time.size());
  for (std::size_t k = 0; k < rows.size(); k += 7) {
    EXPECT_NEAR(rows[k][0], time[k], 1e-9 * std::abs(time[k]) + 1e-15);
    EXPECT_NEAR(rows[k][2], transmitted[k], 1e-9 * std::abs(transmitted[k]) + 1e-15);
  }
}

TEST(SimulateStage, AnInterruptedRunIsWrittenMarkedAndNamedSo) {
  testing::ScratchDir dir("simulate-stage-interrupt");
  SimulateOptions o = tiny(dir / "c.h5");
  const std::atomic<bool> stop{true};
  o.callbacks.interrupt = &stop;
  const SimulateSummary s = simulate_stage(o);
  EXPECT_EQ(s.termination, StageTermination::interrupted) << s.message;
  const data::CaseReader reader(dir / "c.h5");
  EXPECT_EQ(reader.attribute_string("/simulation", "termination"), "interrupted");
}

TEST(SimulateStage, BadOptionsAndOutputsAreRefusedBeforeAnyWork) {
  testing::ScratchDir dir("simulate-stage-bad");
  SimulateOptions o = tiny("");
  EXPECT_THROW(simulate_stage(o), data::InputError);
  o = tiny(dir / "c.h5");
  o.run.num_threads = 0;
  EXPECT_THROW(simulate_stage(o), data::InputError);
  o = tiny(dir / "c.h5");
  o.gauges_csv = dir / "c.h5";  // the case file itself
  try {
    simulate_stage(o);
    FAIL() << "--gauges-csv naming the case file was accepted";
  } catch (const data::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--gauges-csv"), std::string::npos) << e.what();
  }
  o = tiny(dir / "missing-folder" / "c.h5");
  EXPECT_THROW(simulate_stage(o), data::InputError);
  EXPECT_FALSE(fs::exists(dir / "c.h5"));
}

}  // namespace
}  // namespace kolsky::pipelines
