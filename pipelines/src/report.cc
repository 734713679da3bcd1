#include "kolsky/pipelines/report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"
#include "report_builder.h"
#include "report_interactive.h"

namespace kolsky::pipelines {
namespace detail {

std::string format_number(double value, int precision) {
  if (!std::isfinite(value)) return "-";
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

ReportBuilder::ReportBuilder(std::filesystem::path figure_dir)
    : figure_dir_(std::move(figure_dir)) {}

void ReportBuilder::section(const std::string& id, const std::string& title) {
  sections_.push_back(title);
  html_ += "<h2 id=\"" + id + "\">" + html_escape(title) + "</h2>\n";
}

void ReportBuilder::paragraph(const std::string& html) { html_ += "<p>" + html + "</p>\n"; }
void ReportBuilder::raw(const std::string& html) { html_ += html; }

void ReportBuilder::table(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  html_ += "<table><tr>";
  for (const auto& h : header) html_ += "<th>" + html_escape(h) + "</th>";
  html_ += "</tr>\n";
  for (const auto& row : rows) {
    html_ += "<tr>";
    for (const auto& cell : row) html_ += "<td>" + html_escape(cell) + "</td>";
    html_ += "</tr>\n";
  }
  html_ += "</table>\n";
}

namespace {
void write_file(const std::filesystem::path& path, const std::string& bytes) {
  data::write_file_atomically(path, bytes);
}
}  // namespace

void ReportBuilder::plot(const std::string& stem, const LinePlot& plot,
                         const std::string& caption) {
  const std::string svg = render_svg(plot);
  const auto path = figure_dir_ / (stem + ".svg");
  write_file(path, svg);
  figures_.push_back(path);
  html_ += "<figure class=\"plot\" data-figure=\"" + stem + "\">" + svg + "<figcaption>" +
           html_escape(caption) + "</figcaption></figure>\n";
}

void ReportBuilder::field(const std::string& stem, const FieldImage& field, int scale,
                          const std::string& label, const std::string& caption) {
  const auto png = render_field_png(field, scale);
  const auto path = figure_dir_ / (stem + ".png");
  write_file(path, std::string(png.begin(), png.end()));
  figures_.push_back(path);
  html_ += "<figure class=\"field\" data-figure=\"" + stem +
           "\"><div class=\"fieldrow\"><img alt=\"" + html_escape(caption) +
           "\" src=\"data:image/png;base64," + base64(png) + "\"/>" +
           render_colorbar_svg(field, label) + "</div><figcaption>" + html_escape(caption) +
           "</figcaption></figure>\n";
}

void ReportBuilder::overlay_figure(const std::string& stem, const std::vector<unsigned char>& png,
                                   int width_px, int height_px, const std::string& overlay,
                                   const std::string& caption) {
  const std::string w = std::to_string(width_px), h = std::to_string(height_px);
  const std::string data_uri = "data:image/png;base64," + base64(png);
  const std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w +
                          "\" height=\"" + h + "\" viewBox=\"0 0 " + w + " " + h +
                          "\" font-family=\"sans-serif\">\n<image width=\"" + w + "\" height=\"" +
                          h + "\" href=\"" + data_uri + "\"/>\n" + overlay + "</svg>\n";
  const auto path = figure_dir_ / (stem + ".svg");
  write_file(path, svg);
  figures_.push_back(path);
  // Shown at most 760 px wide, the overlay scaled with the image.
  const double shown = std::min(760.0, static_cast<double>(width_px));
  const std::string sw = format_number(shown), sh = format_number(shown * height_px / width_px);
  html_ += "<figure class=\"overlay\" data-figure=\"" + stem +
           "\"><div style=\"position:relative;width:" + sw + "px;height:" + sh +
           "px\"><img alt=\"" + html_escape(caption) + "\" src=\"" + data_uri +
           "\" style=\"position:absolute;left:0;top:0;width:" + sw + "px;height:" + sh +
           "px\"/><svg xmlns=\"http://www.w3.org/2000/svg\" style=\"position:absolute;left:0;"
           "top:0\" width=\"" +
           sw + "\" height=\"" + sh + "\" viewBox=\"0 0 " + w + " " + h +
           "\" font-family=\"sans-serif\">" + overlay + "</svg></div><figcaption>" +
           html_escape(caption) + "</figcaption></figure>\n";
}

void ReportBuilder::begin_row() { html_ += "<div class=\"row\">\n"; }
void ReportBuilder::end_row() { html_ += "</div>\n"; }
void ReportBuilder::missing(const std::string& what) { missing_.push_back(what); }

}  // namespace detail

ReportSummary write_report(const std::filesystem::path& case_path,
                           const std::filesystem::path& out_dir, const ReportOptions& options) {
  const data::CaseReader reader(case_path);
  const auto figure_dir = out_dir / "figures";
  std::filesystem::create_directories(figure_dir);
  detail::ReportBuilder out(figure_dir);
  detail::report_setup(reader, out);
  detail::report_pulses(reader, out);
  detail::report_fields(reader, options.frames, out);
  detail::report_interactive(reader, out);
  detail::report_cracks(reader, out);
  detail::report_crack_comparison(reader, out);
  detail::report_stress_paths(reader, out);
  detail::report_calibration(reader, out);

  std::string missing_html = "<h2 id=\"missing\">Not in this case file</h2>\n";
  if (out.missing_items().empty()) {
    missing_html += "<p>Nothing: every section had its data.</p>\n";
  } else {
    missing_html += "<ul>\n";
    for (const auto& m : out.missing_items()) missing_html += "<li>" + html_escape(m) + "</li>\n";
    missing_html += "</ul>\n";
  }
  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
       << "<title>Kolsky report: " << html_escape(case_path.filename().string()) << "</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;"
          "color:#222}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;"
          "padding:2px 6px;font-size:13px;text-align:left}th{background:#f3f3f3}"
          ".row{display:flex;flex-wrap:wrap;gap:12px}figure{margin:6px}figcaption{font-size:12px;"
          "color:#555;max-width:640px}.fieldrow{display:flex;align-items:flex-start}"
          ".fieldrow img{image-rendering:pixelated;border:1px solid #ccc;background:#888}"
          ".assumed{color:#a60}.warn{color:#b00}</style>\n"
       << "</head><body>\n<h1>Kolsky report</h1>\n<p>Case file: <code>"
       << html_escape(std::filesystem::absolute(case_path).string())
       << "</code>. Units are SI unless a column or axis says otherwise.</p>\n"
       << out.html()
       << missing_html
       // Render check for tests and users: every figure decoded, no script error.
       << "<p id=\"render-check\" style=\"color:#888;font-size:11px\">render check: pending</p>\n"
       << "<script>(function(){var errors=[];window.addEventListener('error',function(e){"
          "errors.push(String(e.message||e));});window.addEventListener('load',function(){"
          "var imgs=document.querySelectorAll('img');var bad=0;for(var i=0;i<imgs.length;i++){"
          "if(!imgs[i].complete||imgs[i].naturalWidth===0)bad++;}"
          "var svgs=document.querySelectorAll('figure svg').length;"
          "document.getElementById('render-check').textContent=(bad===0&&errors.length===0?"
          "'render check: ok':'render check: FAILED')+' images='+imgs.length+' broken='+bad+"
          "' svg='+svgs+' errors='+errors.length+(errors.length?' '+errors.join('; '):'');});"
          "})();</script>\n"
       << "</body></html>\n";
  ReportSummary summary;
  summary.html_path = out_dir / "report.html";
  const auto tmp = out_dir / "report.html.tmp";
  detail::write_file(tmp, page.str());
  std::filesystem::rename(tmp, summary.html_path);
  summary.sections = out.sections();
  summary.missing = out.missing_items();
  summary.figures = out.figures();
  return summary;
}

}  // namespace kolsky::pipelines
