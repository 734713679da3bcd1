// Report section: stress along the paths (the study's Figs. 7 and 8), from
// /simulation/stress_paths/<name>/: points_m (N x 2, specimen frame), frame_time_s (F),
// max_principal_stress_Pa and max_shear_stress_Pa (F x N, tension positive;
// solver/include/kolsky/solver/stress_paths.h). For each path, both quantities against the
// point index (1 .. N, Points 1 and N at the flaw tips for a flaw path) at a few frames spread
// over the record, and a table of where each peaks.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "report_builder.h"

namespace kolsky::pipelines::detail {
namespace {

constexpr int kFramesShown = 4;

// Up to kFramesShown frame indices spread over [0, count), the last included.
std::vector<int> spread_frames(int count) {
  std::set<int> picked;
  for (int q = 1; q <= kFramesShown; ++q) picked.insert(q * count / kFramesShown - 1);
  std::vector<int> out;
  for (int f : picked) {
    if (f >= 0 && f < count) out.push_back(f);
  }
  return out;
}

// A file-name-safe form of a path name.
std::string stem_of(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return out;
}

}  // namespace

void report_stress_paths(const data::CaseReader& reader, ReportBuilder& out) {
  out.section("stress-paths", "Stress along the paths (Figs. 7 and 8)");
  const std::string root = "/simulation/stress_paths";
  std::vector<std::string> names;
  if (reader.exists(root)) {
    for (const auto& p : reader.list(root)) {
      // Direct children: ROOT/NAME (a group holding the path's datasets).
      if (p.size() <= root.size() + 1 || p.compare(0, root.size() + 1, root + "/") != 0) continue;
      const std::string rest = p.substr(root.size() + 1);
      if (rest.find('/') == std::string::npos) names.push_back(rest);
    }
  }
  if (names.empty()) {
    out.missing(root +
                ": stress along the paths (points_m, frame_time_s, max_principal_stress_Pa, "
                "max_shear_stress_Pa per path)");
    out.paragraph("No stress paths in this case file.");
    return;
  }
  out.paragraph(
      "Maximum principal stress sigma_1 (Fig. 7) and maximum shear stress tau_max (Fig. 8, "
      "Eq. 3) of the block under each path point, in-plane values, tension positive, at " +
      std::to_string(kFramesShown) + " frames spread over the record.");
  std::vector<std::vector<std::string>> peaks;
  for (const auto& name : names) {
    const std::string g = root + "/" + name + "/";
    const char* needed[] = {"points_m", "frame_time_s", "max_principal_stress_Pa",
                            "max_shear_stress_Pa"};
    bool complete = true;
    for (const char* d : needed) {
      if (!reader.exists(g + d)) {
        out.missing(g + d);
        complete = false;
      }
    }
    if (!complete) continue;
    const data::RowMatrixXd points = reader.read_matrix(g + "points_m");
    const std::vector<double> times = reader.read_vector(g + "frame_time_s");
    const data::RowMatrixXd sigma1 = reader.read_matrix(g + "max_principal_stress_Pa");
    const data::RowMatrixXd tau = reader.read_matrix(g + "max_shear_stress_Pa");
    const auto n = points.rows();
    const auto f = static_cast<Eigen::Index>(times.size());
    if (sigma1.rows() != f || tau.rows() != f || sigma1.cols() != n || tau.cols() != n || n < 1 ||
        f < 1) {
      out.missing(g + ": datasets of mismatched sizes (" + std::to_string(n) + " points, " +
                  std::to_string(f) + " frame times, stresses " + std::to_string(sigma1.rows()) +
                  " x " + std::to_string(sigma1.cols()) + ")");
      continue;
    }
    out.raw("<h3>Path " + html_escape(name) + "</h3>\n");
    out.paragraph(std::to_string(n) + " points from (" + format_number(points(0, 0) * 1e3) + ", " +
                  format_number(points(0, 1) * 1e3) + ") mm to (" +
                  format_number(points(n - 1, 0) * 1e3) + ", " +
                  format_number(points(n - 1, 1) * 1e3) + ") mm (specimen frame).");
    const auto frames = spread_frames(static_cast<int>(f));
    out.begin_row();
    for (const bool principal : {true, false}) {
      const data::RowMatrixXd& m = principal ? sigma1 : tau;
      LinePlot plot;
      plot.title = (principal ? "Maximum principal stress, " : "Maximum shear stress, ") + name;
      plot.x_label = "point";
      plot.y_label = principal ? "sigma_1 (MPa)" : "tau_max (MPa)";
      for (int k : frames) {
        PlotSeries s;
        s.name = "t = " + format_number(times[static_cast<std::size_t>(k)] * 1e6) + " us";
        s.markers = true;
        for (Eigen::Index i = 0; i < n; ++i) {
          s.x.push_back(static_cast<double>(i + 1));
          s.y.push_back(m(k, i) * 1e-6);
        }
        plot.series.push_back(s);
      }
      out.plot(std::string(principal ? "path_sigma1_" : "path_tau_") + stem_of(name), plot,
               std::string(principal ? "sigma_1" : "tau_max") + " along " + name +
                   " against point index (1 .. " + std::to_string(n) + ").");
    }
    out.end_row();
    // Where each quantity peaks over the whole record.
    for (const bool principal : {true, false}) {
      const data::RowMatrixXd& m = principal ? sigma1 : tau;
      Eigen::Index fr = 0, pt = 0;
      const double peak = m.maxCoeff(&fr, &pt);
      peaks.push_back({name, principal ? "sigma_1" : "tau_max", format_number(peak * 1e-6),
                       std::to_string(pt + 1),
                       format_number(times[static_cast<std::size_t>(fr)] * 1e6)});
    }
  }
  if (!peaks.empty()) {
    out.table({"path", "quantity", "peak (MPa)", "at point", "at t (us)"}, peaks);
  }
}

}  // namespace kolsky::pipelines::detail
