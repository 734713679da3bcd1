#pragma once
// Internal: accumulates the report's HTML, its figure files and the list of what is missing.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kolsky/data/case_file.h"
#include "kolsky/pipelines/svg_plot.h"

namespace kolsky::pipelines::detail {

class ReportBuilder {
 public:
  explicit ReportBuilder(std::filesystem::path figure_dir);
  void section(const std::string& id, const std::string& title);
  void paragraph(const std::string& html);
  void raw(const std::string& html);
  // Table with a header row; cells are HTML-escaped.
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows);
  void plot(const std::string& file_stem, const LinePlot& plot, const std::string& caption);
  void field(const std::string& file_stem, const FieldImage& field, int scale,
             const std::string& label, const std::string& caption);
  // An image (PNG bytes, width x height px) with SVG drawn over it in the image's own pixel
  // coordinates (`overlay`: SVG elements). The page shows an <img> under an inline <svg>; the
  // figure file is one SVG with the image embedded.
  void overlay_figure(const std::string& file_stem, const std::vector<unsigned char>& png,
                      int width_px, int height_px, const std::string& overlay,
                      const std::string& caption);
  // Starts/ends a row of figures shown side by side.
  void begin_row();
  void end_row();
  void missing(const std::string& what);

  const std::string& html() const { return html_; }
  const std::vector<std::string>& missing_items() const { return missing_; }
  const std::vector<std::string>& sections() const { return sections_; }
  const std::vector<std::filesystem::path>& figures() const { return figures_; }

 private:
  std::filesystem::path figure_dir_;
  std::string html_;
  std::vector<std::string> missing_;
  std::vector<std::string> sections_;
  std::vector<std::filesystem::path> figures_;
};

// Section writers (report_*.cc). Each adds what the case file has, and lists what it lacks.
void report_setup(const data::CaseReader& reader, ReportBuilder& out);
void report_pulses(const data::CaseReader& reader, ReportBuilder& out);
void report_fields(const data::CaseReader& reader, const std::vector<int>& frames,
                   ReportBuilder& out);
void report_calibration(const data::CaseReader& reader, ReportBuilder& out);
void report_cracks(const data::CaseReader& reader, ReportBuilder& out);
void report_stress_paths(const data::CaseReader& reader, ReportBuilder& out);

void report_crack_comparison(const data::CaseReader& reader, ReportBuilder& out);

std::string format_number(double value, int precision = 4);

// The camera frame to draw over (report_cracks.cc): the last synthetic frame beside the DIC
// reference image, else the DIC reference image, else the specimen in the camera's pixels.
struct Background {
  cv::Mat grey;  // 8-bit, camera size
  std::string what;
};
Background camera_background(const data::CaseReader& reader, const data::Scenario& s);

}  // namespace kolsky::pipelines::detail
