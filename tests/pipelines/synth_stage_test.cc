// The synth stage called from C++ (kolsky/pipelines/synthetic_experiment.h): the frames and
// gauge samples it reports are those it wrote and recorded in /experiment/synthetic; the
// interrupt flag leaves no case file.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <string>

#include "kolsky/data/case_file.h"
#include "kolsky/pipelines/synthetic_experiment.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

data::Scenario tiny() {
  return data::override_scenario(
      data::load_scenario(testing::scenario_dir() / "study" / "specimen-I-100MPa.toml"),
      {{"mesh.max_element_size_mm", 3.0}, {"output.end_time_us", 12.0}});
}

TEST(SynthStage, WhatItReportsIsWhatItWrote) {
  testing::ScratchDir dir("synth-stage");
  SynthOptions o;
  o.case_path = dir / "c.h5";
  o.frames_dir = dir / "frames";
  o.supersampling = 1;
  const SynthSummary s = make_synthetic_experiment(tiny(), o);
  ASSERT_EQ(s.termination, StageTermination::finished) << s.message;
  const data::CaseReader reader(o.case_path);
  const auto frame_index = reader.read_int_vector("/experiment/synthetic/frame_index");
  EXPECT_EQ(static_cast<int>(frame_index.size()), s.frames_written);
  EXPECT_EQ(s.frame_files.size(), frame_index.size());
  for (const auto& f : s.frame_files) EXPECT_TRUE(fs::exists(f)) << f;
  std::ifstream csv(s.gauges_csv);
  std::string line;
  std::size_t rows = 0;
  std::getline(csv, line);
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, reader.read_vector("/experiment/synthetic/gauge_time").size());
  EXPECT_GT(rows, 0u);
}

TEST(SynthStage, ASetFlagWritesNoCaseFile) {
  testing::ScratchDir dir("synth-stage-flag");
  SynthOptions o;
  o.case_path = dir / "c.h5";
  o.frames_dir = dir / "frames";
  const std::atomic<bool> stop{true};
  o.interrupt = &stop;
  const SynthSummary s = make_synthetic_experiment(tiny(), o);
  EXPECT_EQ(s.termination, StageTermination::interrupted);
  EXPECT_FALSE(fs::exists(o.case_path));
}

}  // namespace
}  // namespace kolsky::pipelines
