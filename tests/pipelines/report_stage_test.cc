// The report stage called from C++ (kolsky/pipelines/report_stage.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/report_stage.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;

// The report stage on a case file holding only /setup: it lists what is missing, it does not
// fail.
TEST(ReportStage, ACaseFileWithOnlyItsSetupIsReportedWithWhatItLacks) {
  testing::ScratchDir dir("report-stage");
  data::write_setup(dir / "c.h5", data::load_scenario(testing::scenario_dir() / "study" /
                                                      "specimen-I-100MPa.toml"));
  ReportStageOptions o;
  o.case_path = dir / "c.h5";
  o.out_dir = dir / "r";
  std::vector<std::string> notices;
  o.callbacks.notice = [&](const std::string& n) { notices.push_back(n); };
  const ReportStageSummary s = report_stage(o);
  EXPECT_EQ(s.termination, StageTermination::finished);
  EXPECT_TRUE(fs::exists(s.report.html_path));
  EXPECT_FALSE(s.report.missing.empty());
  EXPECT_EQ(notices.size(), s.report.missing.size());
  o.out_dir = dir / "c.h5";  // a file, not a folder
  EXPECT_THROW(report_stage(o), data::InputError);
}

}  // namespace
}  // namespace kolsky::pipelines
