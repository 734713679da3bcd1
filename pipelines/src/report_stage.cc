#include "kolsky/pipelines/report_stage.h"

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"

namespace kolsky::pipelines {

bool ReportStageOptions::validate(std::string* error) const {
  if (case_path.empty()) {
    *error = "the case file (CASE) is required";
    return false;
  }
  if (out_dir.empty()) {
    *error = "key '--out': the output folder is required";
    return false;
  }
  return true;
}

ReportStageSummary report_stage(const ReportStageOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError(error);
  data::check_output_folder(o.out_dir, "--out");
  ReportStageSummary s;
  s.report = write_report(o.case_path, o.out_dir, o.report);
  s.termination = StageTermination::finished;
  s.message = std::to_string(s.report.sections.size()) + " sections, " +
              std::to_string(s.report.figures.size()) + " figures, " +
              std::to_string(s.report.missing.size()) + " items missing";
  for (const auto& m : s.report.missing) o.callbacks.say("missing " + m);
  return s;
}

}  // namespace kolsky::pipelines
