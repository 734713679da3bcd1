// `kolsky tradeoff`, the output: tradeoff.html (self-contained, inline SVG), CSV files and the
// charts as SVG files (tradeoff.h; docs/tradeoff.md).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/svg_plot.h"
#include "kolsky/pipelines/tradeoff.h"

namespace kolsky::pipelines {
namespace {
namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  data::write_file_atomically(path, text);
}

// CSV cell: a number with enough digits, empty for a non-finite value.
std::string cell(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(8) << v;
  return s.str();
}

std::string num(double v, int precision = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string size_label(double h_m) { return num(h_m * 1e3, 3) + " mm"; }

std::string table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) {
  std::string html = "<table><tr>";
  for (const auto& h : header) html += "<th>" + html_escape(h) + "</th>";
  html += "</tr>\n";
  for (const auto& row : rows) {
    html += "<tr>";
    for (const auto& c : row) html += "<td>" + html_escape(c) + "</td>";
    html += "</tr>\n";
  }
  return html + "</table>\n";
}

}  // namespace

const std::vector<std::string>& solver_csv_columns() {
  static const std::vector<std::string> columns = {"element_size_mm",
                                                   "reference",
                                                   "finished",
                                                   "blocks",
                                                   "semi_springs",
                                                   "time_step_ns",
                                                   "steps",
                                                   "mesh_wall_s",
                                                   "wall_s",
                                                   "cpu_s",
                                                   "reflected_error",
                                                   "transmitted_error",
                                                   "gauge_error",
                                                   "peak_reflected_strain",
                                                   "peak_transmitted_strain",
                                                   "broken_springs",
                                                   "tension_breaks",
                                                   "shear_breaks",
                                                   "crack_initiation_us",
                                                   "crack_initiation_difference_us"};
  return columns;
}

const std::vector<std::string>& dic_csv_columns() {
  static const std::vector<std::string> columns = {
      "interpolation",   "subset_radius_px", "spacing_px",   "points", "valid_points",
      "compared_points", "rms_error_px",     "max_error_px", "wall_s", "cpu_s",
      "points_per_s",    "points_per_cpu_s"};
  return columns;
}

TradeoffFiles write_tradeoff(const TradeoffResult& r, const fs::path& out_dir) {
  TradeoffFiles files;
  const fs::path figure_dir = out_dir / "figures";
  fs::create_directories(figure_dir);

  // CSV: one row per element size, one per DIC case, and the compared gauge records.
  {
    std::ostringstream csv;
    const auto& cols = solver_csv_columns();
    for (std::size_t k = 0; k < cols.size(); ++k) csv << (k ? "," : "") << cols[k];
    csv << "\n";
    for (const auto& s : r.solver) {
      csv << cell(s.element_size_m * 1e3) << "," << (s.reference ? 1 : 0) << "," << (s.ok ? 1 : 0)
          << "," << s.blocks << "," << s.semi_springs << "," << cell(s.time_step_s * 1e9) << ","
          << s.steps << "," << cell(s.mesh_wall_s) << "," << cell(s.wall_s) << "," << cell(s.cpu_s)
          << "," << cell(s.reflected_error) << "," << cell(s.transmitted_error) << ","
          << cell(s.gauge_error) << "," << cell(s.peak_reflected_strain) << ","
          << cell(s.peak_transmitted_strain) << "," << s.broken_springs << "," << s.tension_breaks
          << "," << s.shear_breaks << "," << cell(s.crack_initiation_s * 1e6) << ","
          << cell(s.crack_initiation_difference_s * 1e6) << "\n";
    }
    files.solver_csv = out_dir / "tradeoff_solver.csv";
    write_file(files.solver_csv, csv.str());
  }
  {
    std::ostringstream csv;
    const auto& cols = dic_csv_columns();
    for (std::size_t k = 0; k < cols.size(); ++k) csv << (k ? "," : "") << cols[k];
    csv << "\n";
    for (const auto& d : r.dic) {
      csv << dic::interpolation_name(d.interpolation) << "," << d.subset_radius_px << ","
          << d.spacing_px << "," << d.points << "," << d.valid_points << "," << d.compared_points
          << "," << cell(d.rms_error_px) << "," << cell(d.max_error_px) << "," << cell(d.wall_s)
          << "," << cell(d.cpu_s) << "," << cell(d.points_per_s) << "," << cell(d.points_per_cpu_s)
          << "\n";
    }
    files.dic_csv = out_dir / "tradeoff_dic.csv";
    write_file(files.dic_csv, csv.str());
  }
  {
    // Gauge records: face time, then reflected and transmitted strain per element size.
    std::ostringstream csv;
    csv << "face_time_us";
    for (const auto& s : r.solver) {
      const std::string h = num(s.element_size_m * 1e3, 4);
      csv << ",reflected_" << h << "mm,transmitted_" << h << "mm";
    }
    csv << "\n";
    std::size_t n = 0;
    for (const auto& s : r.solver) n = std::max(n, s.reflected_record.size());
    for (std::size_t k = 0; k < n; ++k) {
      csv << cell(static_cast<double>(k) * r.gauge_compare_interval_s * 1e6);
      for (const auto& s : r.solver) {
        csv << "," << (k < s.reflected_record.size() ? cell(s.reflected_record[k]) : "") << ","
            << (k < s.transmitted_record.size() ? cell(s.transmitted_record[k]) : "");
      }
      csv << "\n";
    }
    files.gauges_csv = out_dir / "tradeoff_gauges.csv";
    write_file(files.gauges_csv, csv.str());
  }

  // Charts.
  std::string body;
  auto figure = [&](const std::string& stem, const LinePlot& plot, const std::string& caption) {
    const std::string svg = render_svg(plot);
    const fs::path path = figure_dir / (stem + ".svg");
    write_file(path, svg);
    files.figures.push_back(path);
    body += "<figure data-figure=\"" + stem + "\">" + svg + "<figcaption>" + html_escape(caption) +
            "</figcaption></figure>\n";
  };

  body +=
      "<h2 id=\"solver\">(a) Solver: element size</h2>\n<p>Each element size is one CDEM "
      "run of the scenario to " +
      num(r.end_time_s * 1e6) +
      " us with brittle fracture on (PAPER.md Eqs. 3-6); the finest is the reference. "
      "Gauge-pulse error: RMS difference of the reflected and transmitted gauge records "
      "(1D bar theory, face time 0 to the end time) to the reference's, relative to the "
      "reference's peak. Crack initiation: the first broken semi-spring. Time: the "
      "simulation alone (meshing apart), " +
      std::to_string(r.num_threads) + " thread(s).</p>\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& s : r.solver) {
      rows.push_back({size_label(s.element_size_m) + (s.reference ? " (reference)" : ""),
                      s.ok ? "finished" : "failed: " + s.message, std::to_string(s.blocks),
                      num(s.time_step_s * 1e9), std::to_string(s.steps), num(s.wall_s),
                      num(s.cpu_s), num(100 * s.reflected_error), num(100 * s.transmitted_error),
                      num(100 * s.gauge_error), num(s.crack_initiation_s * 1e6, 4),
                      num(s.crack_initiation_difference_s * 1e6),
                      std::to_string(s.broken_springs) + " (" + std::to_string(s.tension_breaks) +
                          " T, " + std::to_string(s.shear_breaks) + " S)"});
    }
    body += table({"element size", "run", "blocks", "step (ns)", "steps", "wall (s)", "CPU (s)",
                   "reflected error (%)", "transmitted error (%)", "gauge error (%)",
                   "crack initiation (us)", "difference (us)", "broken springs"},
                  rows);
  }
  PlotSeries gauge_series{"gauge-pulse error", {}, {}, "#1f77b4", false, true, {}};
  PlotSeries crack_series{"|t_init - t_ref|", {}, {}, "#d62728", false, true, {}};
  PlotSeries size_series{"wall time", {}, {}, "#2ca02c", false, true, {}};
  for (const auto& s : r.solver) {
    if (!s.ok) continue;
    size_series.x.push_back(s.element_size_m * 1e3);
    size_series.y.push_back(s.wall_s);
    if (s.reference) continue;
    gauge_series.x.push_back(s.wall_s);
    gauge_series.y.push_back(100 * s.gauge_error);
    gauge_series.point_labels.push_back(size_label(s.element_size_m));
    if (std::isfinite(s.crack_initiation_difference_s)) {
      crack_series.x.push_back(s.wall_s);
      crack_series.y.push_back(std::abs(s.crack_initiation_difference_s) * 1e6);
      crack_series.point_labels.push_back(size_label(s.element_size_m));
    }
  }
  body += "<div class=\"row\">\n";
  {
    LinePlot p;
    p.title = "Gauge-pulse error against wall time";
    p.x_label = "wall time of the simulation (s)";
    p.y_label = "RMS error / reference peak (%)";
    p.log_x = true;
    p.series = {gauge_series};
    figure("solver_gauge_error", p,
           "Combined reflected and transmitted gauge-record error against the finest mesh, "
           "one point per element size.");
  }
  {
    LinePlot p;
    p.title = "Crack-initiation time against wall time";
    p.x_label = "wall time of the simulation (s)";
    p.y_label = "|t_init - t_init,reference| (us)";
    p.log_x = true;
    p.series = {crack_series};
    figure("solver_crack_initiation", p,
           "Difference of the first spring break to the finest mesh's, one point per element "
           "size (sizes without a break are left out).");
  }
  {
    LinePlot p;
    p.title = "Wall time against element size";
    p.x_label = "element size (mm)";
    p.y_label = "wall time (s)";
    p.log_x = p.log_y = true;
    p.series = {size_series};
    figure("solver_wall_time", p, "Cost of one run against element size (log-log).");
  }
  body += "</div>\n<div class=\"row\">\n";
  for (const bool reflected : {true, false}) {
    LinePlot p;
    p.title = reflected ? "Reflected gauge record" : "Transmitted gauge record";
    p.x_label = "time at the face (us)";
    p.y_label = "bar strain (compression positive, microstrain)";
    for (const auto& s : r.solver) {
      if (!s.ok) continue;
      PlotSeries series;
      series.name = size_label(s.element_size_m);
      series.dashed = !s.reference;
      const auto& rec = reflected ? s.reflected_record : s.transmitted_record;
      for (std::size_t k = 0; k < rec.size(); ++k) {
        series.x.push_back(static_cast<double>(k) * r.gauge_compare_interval_s * 1e6);
        series.y.push_back(rec[k] * 1e6);
      }
      p.series.push_back(series);
    }
    figure(reflected ? "solver_reflected" : "solver_transmitted", p,
           std::string("The compared ") + (reflected ? "reflected" : "transmitted") +
               " records (the reference solid).");
  }
  body += "</div>\n";

  body +=
      "<h2 id=\"dic\">(b) DIC: subset radius and interpolation</h2>\n<p>One generated speckle "
      "pair (the dic module's analytic pattern rendered at exactly displaced points, 1 % noise, "
      "10-bit) with a known field: a translation plus a sinusoid. Error: RMS of (u, v) against "
      "the exact field over valid points whose subsets are whole; speed: valid points per "
      "second of the correlation (wall and CPU), " +
      std::to_string(r.num_threads) + " thread(s).</p>\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& d : r.dic) {
      rows.push_back({dic::interpolation_name(d.interpolation), std::to_string(d.subset_radius_px),
                      std::to_string(d.spacing_px),
                      std::to_string(d.valid_points) + " / " + std::to_string(d.points),
                      num(d.rms_error_px, 3), num(d.max_error_px, 3), num(d.wall_s), num(d.cpu_s),
                      num(d.points_per_s, 4), num(d.points_per_cpu_s, 4)});
    }
    body += table(
        {"interpolation", "subset radius (px)", "spacing (px)", "valid / points", "RMS error (px)",
         "max error (px)", "wall (s)", "CPU (s)", "points/s (wall)", "points/s (CPU)"},
        rows);
  }
  {
    LinePlot p;
    p.title = "DIC error against speed";
    p.x_label = "valid points per second (wall)";
    p.y_label = "RMS displacement error (px)";
    p.log_x = p.log_y = true;
    std::vector<dic::Interpolation> seen;
    for (const auto& d : r.dic) {
      if (std::find(seen.begin(), seen.end(), d.interpolation) == seen.end())
        seen.push_back(d.interpolation);
    }
    for (const auto interp : seen) {
      PlotSeries series;
      series.name = dic::interpolation_name(interp);
      series.markers = true;
      for (const auto& d : r.dic) {
        if (d.interpolation != interp) continue;
        series.x.push_back(d.points_per_s);
        series.y.push_back(d.rms_error_px);
        series.point_labels.push_back("R" + std::to_string(d.subset_radius_px));
      }
      p.series.push_back(series);
    }
    body += "<div class=\"row\">\n";
    figure("dic_error_speed", p, "One point per subset radius (R in px), per interpolation.");
    body += "</div>\n";
  }

  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
       << "<title>Kolsky trade-off: " << html_escape(r.scenario_name) << "</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;"
          "color:#222}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;"
          "padding:2px 6px;font-size:13px;text-align:left}th{background:#f3f3f3}"
          ".row{display:flex;flex-wrap:wrap;gap:12px}figure{margin:6px}figcaption{font-size:12px;"
          "color:#555;max-width:640px}</style>\n"
       << "</head><body>\n<h1>Accuracy against speed</h1>\n<p>Scenario: "
       << html_escape(r.scenario_name) << ". Result: <b>"
       << tradeoff_termination_name(r.termination) << "</b> (" << html_escape(r.message)
       << "). Machine: " << std::thread::hardware_concurrency()
       << " hardware threads; load average (1, 5, 15 min) " << html_escape(r.load_before)
       << " before and " << html_escape(r.load_after)
       << " after. Wall times on a loaded machine are pessimistic; the CPU columns are the "
          "better measure of the work.</p>\n"
       << body << "</body></html>\n";
  files.html = out_dir / "tradeoff.html";
  write_file(files.html, page.str());
  return files;
}

}  // namespace kolsky::pipelines
