// `kolsky report CASE.h5 --out DIR [--frames LIST]`.
#include <iostream>
#include <memory>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/pipelines/report.h"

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
    data::check_output_folder(a->out, "--out");
    const ReportSummary s = write_report(a->case_path, a->out, ReportOptions{a->frames});
    std::cout << "report: " << s.sections.size() << " sections, " << s.figures.size()
              << " figures, " << s.missing.size() << " items missing\n";
    for (const auto& m : s.missing) std::cout << "report: missing " << m << "\n";
    std::cout << s.html_path.string() << "\n";
  });
}

}  // namespace kolsky::pipelines
