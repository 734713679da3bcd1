// Report section: the calibration (/calibration): parameters with uncertainty, correlations,
// combinations the data cannot tell apart, cost per iteration.
#include <cmath>

#include "report_builder.h"

namespace kolsky::pipelines::detail {

void report_calibration(const data::CaseReader& r, ReportBuilder& out) {
  out.section("calibration", "Calibration");
  if (!r.exists("/calibration/parameters/name")) {
    out.paragraph("No calibration stored.");
    out.missing("/calibration: fitted parameters (kolsky calibrate)");
    return;
  }
  const std::string g = "/calibration";
  out.paragraph("Termination: <b>" + html_escape(r.attribute_string(g, "termination")) + "</b> (" +
                (r.attribute_int(g, "converged") != 0 ? "converged" : "not converged") + "). " +
                html_escape(r.attribute_string(g, "message")) +
                " Simulations used: " + std::to_string(r.attribute_int(g, "simulations")) +
                "; wall time " + format_number(r.attribute_double(g, "wall_time_s")) + " s; cost " +
                format_number(r.attribute_double(g, "initial_cost")) + " to " +
                format_number(r.attribute_double(g, "final_cost")) + ".");
  const std::string p = g + "/parameters/";
  const auto names = r.read_strings(p + "name");
  const auto units = r.read_strings(p + "unit");
  const auto free = r.read_int_vector(p + "free");
  const auto start = r.read_vector(p + "start");
  const auto result = r.read_vector(p + "result");
  const auto sd = r.read_vector(p + "sd");
  const auto lower = r.read_vector(p + "lower");
  const auto upper = r.read_vector(p + "upper");
  const auto ident = r.read_int_vector(p + "identifiable");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const bool is_free = free[i] != 0;
    const bool measured = !is_free || ident[i] != 0;
    rows.push_back({names[i], units[i], is_free ? "free" : "fixed", format_number(start[i], 6),
                    measured ? format_number(result[i], 6) : "not identifiable",
                    is_free && measured ? format_number(sd[i], 3) : "-",
                    "[" + format_number(lower[i]) + ", " + format_number(upper[i]) + "]"});
  }
  out.table({"parameter", "unit", "", "start", "result", "standard deviation", "bounds"}, rows);
  const std::string u = g + "/uncertainty/";
  if (r.exists(u + "unidentified_directions")) {
    const auto dirs = r.read_strings(u + "unidentified_directions");
    if (!dirs.empty()) {
      std::string list = "<ul class=\"warn\">";
      for (const auto& d : dirs) list += "<li>" + html_escape(d) + "</li>";
      out.raw(
          "<p>Combinations this shot cannot tell apart (their members' individual values are "
          "not measurements):</p>" +
          list + "</ul>\n");
    }
  }
  if (r.exists(u + "correlation") && r.attribute_int("/calibration/uncertainty", "computed") != 0) {
    const auto free_names = r.read_strings(u + "free_names");
    const auto cor = r.read_matrix(u + "correlation");
    std::vector<std::vector<std::string>> crows;
    for (Eigen::Index i = 0; i < cor.rows(); ++i) {
      std::vector<std::string> row{free_names[static_cast<std::size_t>(i)]};
      for (Eigen::Index j = 0; j < cor.cols(); ++j) row.push_back(format_number(cor(i, j), 3));
      crows.push_back(row);
    }
    std::vector<std::string> header{"correlation"};
    header.insert(header.end(), free_names.begin(), free_names.end());
    out.table(header, crows);
  } else {
    out.missing("/calibration/uncertainty: no covariance was computed");
  }
  if (r.exists(g + "/iterations/cost")) {
    const auto cost = r.read_vector(g + "/iterations/cost");
    const auto sims = r.read_int_vector(g + "/iterations/simulations");
    std::vector<double> x(sims.begin(), sims.end()), y;
    for (double c : cost) y.push_back(c > 0 && std::isfinite(c) ? std::log10(c) : NAN);
    out.plot("calibration_cost",
             LinePlot{"Cost per iteration",
                      "simulations used",
                      "log10 cost",
                      {{"cost", x, y, "", false, false, {}}},
                      480,
                      320,
                      false,
                      false},
             "Ceres cost (weighted sum of squares / 2) against the simulations used.");
  }
}

}  // namespace kolsky::pipelines::detail
