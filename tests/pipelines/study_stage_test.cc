// The study stage called from C++ (kolsky/pipelines/study.h): rows out for the scenes in, each
// row agreeing with the per-scene crack file written apart; the summaries written apart; the
// interrupt flag; bad options.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "kolsky/data/error.h"
#include "kolsky/pipelines/study.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

StudyOptions coarse(const fs::path& out) {
  StudyOptions o;
  o.scenarios_dir = testing::scenario_dir() / "study";
  o.scenes = {"specimen-III-150MPa"};
  o.out_dir = out;
  o.element_size_m = 3e-3;
  o.end_time_s = 60e-6;
  o.jobs = 1;
  return o;
}

TEST(StudyStage, ARowAgreesWithItsCrackFileAndTheSummariesAreWrittenApart) {
  testing::ScratchDir dir("study-stage");
  StudyOptions o = coarse(dir.path());
  int scenes_seen = 0;
  o.on_scene = [&](const SceneRow& row, const std::vector<SceneRow>& so_far) {
    ++scenes_seen;
    EXPECT_EQ(row.scene, "specimen-III-150MPa");
    EXPECT_EQ(so_far.size(), 1u);
  };
  const StudySummary s = study_stage(o);
  ASSERT_EQ(s.termination, StageTermination::finished) << s.message;
  EXPECT_EQ(scenes_seen, 1);
  ASSERT_EQ(s.rows.size(), 1u);
  const SceneRow& row = s.rows[0];
  EXPECT_EQ(row.status, "finished");
  EXPECT_DOUBLE_EQ(row.element_size_mm, 3.0);
  EXPECT_DOUBLE_EQ(row.peak_MPa, 150.0);
  // cracks.csv, written by the stage: one line per broken semi-spring, the first at the row's
  // first crack.
  std::ifstream in(dir / "specimen-III-150MPa" / "cracks.csv");
  std::string line;
  std::getline(in, line);
  int lines = 0;
  double first_us = std::numeric_limits<double>::infinity();
  while (std::getline(in, line)) {
    ++lines;
    first_us = std::min(first_us, std::stod(line.substr(0, line.find(','))));
  }
  EXPECT_EQ(lines, row.broken_tension + row.broken_shear);
  if (lines > 0) {
    EXPECT_NEAR(first_us, row.first_crack_us, 1e-6 * first_us);
  }
  EXPECT_FALSE(fs::exists(dir / "summary.csv"));  // the stage does not write the summaries
  write_study_summaries(dir.path(), s.rows);
  std::ifstream csv(dir / "summary.csv");
  std::string header, values;
  std::getline(csv, header);
  std::getline(csv, values);
  EXPECT_EQ(header.rfind("scene,status,", 0), 0u) << header;
  EXPECT_EQ(values.rfind("specimen-III-150MPa,finished,", 0), 0u) << values;
}

TEST(StudyStage, ASetFlagStartsNoSceneAndBadOptionsAreRefused) {
  testing::ScratchDir dir("study-stage-flag");
  StudyOptions o = coarse(dir.path());
  const std::atomic<bool> stop{true};
  o.callbacks.interrupt = &stop;
  const StudySummary s = study_stage(o);
  EXPECT_EQ(s.termination, StageTermination::interrupted);
  EXPECT_TRUE(s.rows.empty());
  o = coarse(dir.path());
  o.scenes = {"specimen-IV-100MPa"};
  EXPECT_THROW(study_stage(o), data::InputError);
  o = coarse(dir.path());
  o.jobs = 0;
  EXPECT_THROW(study_stage(o), data::InputError);
}

}  // namespace
}  // namespace kolsky::pipelines
