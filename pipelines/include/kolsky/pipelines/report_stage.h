#pragma once
// The report stage (`kolsky report`): the report of a case file (report.h, write_report) as a
// stage: its output folder checked first, its result with a termination.
#include <filesystem>
#include <string>

#include "kolsky/pipelines/report.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

struct ReportStageOptions {
  std::filesystem::path case_path;  // required: an existing case file
  std::filesystem::path out_dir;    // required (--out): report.html and figures/
  ReportOptions report;
  StageCallbacks callbacks;  // notices: one line per item the case file lacks

  bool validate(std::string* error) const;
};

struct ReportStageSummary {
  StageTermination termination = StageTermination::failed;
  std::string message;  // "N sections, M figures, K items missing"
  ReportSummary report;
};

// Throws data::InputError for bad options or an unusable output folder, data::CaseFileError
// when the case file cannot be read at all. Sections whose data are absent are listed as
// missing, not a failure.
ReportStageSummary report_stage(const ReportStageOptions& options);

}  // namespace kolsky::pipelines
