// `kolsky report CASE.h5 --out DIR [--frames LIST]`.
#include <iostream>
#include <memory>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/pipelines/report_stage.h"

namespace kolsky::pipelines {

void add_report_command(CLI::App& app) {
  struct Args {
    std::string case_path, out;
    std::vector<int> frames;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML page (plus figure files) of what a case file holds: "
      "simulation against experiment, side by side");
  cmd->add_option("CASE", a->case_path, "Case file (HDF5)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Folder for report.html and figures/")->required();
  cmd->add_option("--frames", a->frames, "Camera frames for the field comparisons")->delimiter(',');
  cmd->callback([a] {
    ReportStageOptions o;
    o.case_path = a->case_path;
    o.out_dir = a->out;
    o.report.frames = a->frames;
    const ReportStageSummary s = report_stage(o);
    std::cout << "report: " << s.message << "\n";
    for (const auto& m : s.report.missing) std::cout << "report: missing " << m << "\n";
    std::cout << s.report.html_path.string() << "\n";
  });
}

}  // namespace kolsky::pipelines
