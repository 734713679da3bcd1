#pragma once
// `kolsky report`: one self-contained HTML page (figures inline: SVG plots, PNG fields as data
// URIs; no network resources) plus every figure as a file, showing what a case file holds.
// Sections whose data are absent are listed as missing instead of failing.
#include <filesystem>
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct ReportOptions {
  // Camera frames shown in the field comparisons; empty: three spread over the record.
  std::vector<int> frames;
};

struct ReportSummary {
  std::filesystem::path html_path;
  std::vector<std::string> sections;  // titles of the sections written
  std::vector<std::string> missing;   // what the case file lacks, one line each
  std::vector<std::filesystem::path> figures;
};

// Throws data::CaseFileError when the case file cannot be read at all.
ReportSummary write_report(const std::filesystem::path& case_path,
                           const std::filesystem::path& out_dir, const ReportOptions& options);

}  // namespace kolsky::pipelines
