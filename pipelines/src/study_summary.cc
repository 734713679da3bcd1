// The study's summary tables (study.h, write_study_summaries; docs/study.md).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "kolsky/data/atomic_file.h"
#include "kolsky/pipelines/study.h"

namespace kolsky::pipelines {

namespace fs = std::filesystem;

namespace {

std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

struct Column {
  std::string name;
  std::vector<std::string> values;
};

std::vector<Column> summary_columns(const std::vector<SceneRow>& rows) {
  std::vector<Column> cols;
  auto add = [&](const std::string& name, auto value) {
    Column c{name, {}};
    for (const auto& r : rows) c.values.push_back(value(r));
    cols.push_back(std::move(c));
  };
  add("scene", [](const SceneRow& r) { return r.scene; });
  add("status", [](const SceneRow& r) { return r.status; });
  add("hole", [](const SceneRow& r) { return std::string(r.hole ? "kept" : "removed"); });
  add("peak_MPa", [](const SceneRow& r) { return num(r.peak_MPa); });
  add("element_size_mm", [](const SceneRow& r) { return num(r.element_size_mm); });
  add("end_time_us", [](const SceneRow& r) { return num(r.end_time_us); });
  add("blocks", [](const SceneRow& r) { return std::to_string(r.blocks); });
  add("semi_springs", [](const SceneRow& r) { return std::to_string(r.springs); });
  add("first_crack_us", [](const SceneRow& r) { return num(r.first_crack_us); });
  add("broken_tension_fraction",
      [](const SceneRow& r) { return num(double(r.broken_tension) / r.springs); });
  add("broken_shear_fraction",
      [](const SceneRow& r) { return num(double(r.broken_shear) / r.springs); });
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_broken",
        [k](const SceneRow& r) { return std::to_string(r.regions.total(k)); });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_crack_mm",
        [k](const SceneRow& r) { return r.lengths ? num(r.lengths->broken_m[k] * 1e3) : ""; });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_open_mm",
        [k](const SceneRow& r) { return r.lengths ? num(r.lengths->open_m[k] * 1e3) : ""; });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_open_cracks", [k](const SceneRow& r) {
      return r.open_cracks ? std::to_string(r.open_cracks->count[k]) : std::string();
    });
  }
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_longest_open_mm", [k](const SceneRow& r) {
      return r.open_cracks ? num(r.open_cracks->longest_m[k] * 1e3) : std::string();
    });
  }
  // Open cracks that link two features (a removed hole links nothing: empty cells).
  auto links = [&](const std::string& name, bool needs_hole, int solver::OpenCrackLinks::*which) {
    add("open_cracks_" + name, [=](const SceneRow& r) {
      if (!r.open_cracks || (needs_hole && !r.hole)) return std::string();
      return std::to_string(r.open_cracks->links.*which);
    });
  };
  links("perpendicular_to_hole", true, &solver::OpenCrackLinks::perpendicular_hole);
  links("hole_to_inclined", true, &solver::OpenCrackLinks::hole_inclined);
  links("flaw_to_flaw", false, &solver::OpenCrackLinks::perpendicular_inclined);
  // When each link first formed (empty: not by the end, or no hole).
  auto link_time = [&](const std::string& name, bool needs_hole,
                       double solver::OpenCrackLinkTimes::*which) {
    add(name + "_link_us", [=](const SceneRow& r) {
      if (!r.link_times || (needs_hole && !r.hole)) return std::string();
      return num((*r.link_times).*which * 1e6);  // num() leaves +infinity empty
    });
  };
  link_time("perpendicular_to_hole", true, &solver::OpenCrackLinkTimes::perpendicular_hole_s);
  link_time("hole_to_inclined", true, &solver::OpenCrackLinkTimes::hole_inclined_s);
  link_time("flaw_to_flaw", false, &solver::OpenCrackLinkTimes::perpendicular_inclined_s);
  for (int k = 0; k < solver::kNumCrackRegions; ++k) {
    add(solver::crack_region_name(k) + "_first_us",
        [k](const SceneRow& r) { return num(r.regions.first_time_s[k] * 1e6); });
  }
  std::vector<std::string> path_names;
  for (const auto& r : rows) {
    for (const auto& p : r.paths) {
      if (std::find(path_names.begin(), path_names.end(), p.name) == path_names.end())
        path_names.push_back(p.name);
    }
  }
  for (const auto& name : path_names) {
    auto field = [&](const std::string& suffix, auto get) {
      add(name + "_" + suffix, [=](const SceneRow& r) {
        for (const auto& p : r.paths) {
          if (p.name == name) return get(p);
        }
        return std::string();
      });
    };
    // A window without frames has no peak: empty cells.
    auto peak_fields = [&](const std::string& prefix, solver::StressPathPeak PathPeak::*which) {
      field(prefix + "principal_MPa",
            [which](const PathPeak& p) { return num((p.*which).max_principal_Pa * 1e-6); });
      field(prefix + "principal_point", [which](const PathPeak& p) {
        return (p.*which).frames > 0 ? std::to_string((p.*which).principal_point) : std::string();
      });
      field(prefix + "principal_us",
            [which](const PathPeak& p) { return num((p.*which).principal_time_s * 1e6); });
      field(prefix + "shear_MPa",
            [which](const PathPeak& p) { return num((p.*which).max_shear_Pa * 1e-6); });
      field(prefix + "shear_point", [which](const PathPeak& p) {
        return (p.*which).frames > 0 ? std::to_string((p.*which).shear_point) : std::string();
      });
      field(prefix + "shear_us",
            [which](const PathPeak& p) { return num((p.*which).shear_time_s * 1e6); });
    };
    peak_fields("peak_", &PathPeak::run);
    field("prefailure_distance_mm",
          [](const PathPeak& p) { return num(p.prefailure_distance_m * 1e3); });
    field("prefailure_end_us", [](const PathPeak& p) { return num(p.prefailure_end_s * 1e6); });
    peak_fields("prefailure_peak_", &PathPeak::prefailure);
    field("principal_point_at_first_crack", [](const PathPeak& p) {
      return p.principal_point_at_first_crack > 0 ? std::to_string(p.principal_point_at_first_crack)
                                                  : std::string();
    });
  }
  add("wall_s", [](const SceneRow& r) { return num(r.wall_s, 3); });
  return cols;
}

}  // namespace

std::string describe_scene_row(const SceneRow& r) {
  std::ostringstream line;
  line << "first crack "
       << (std::isfinite(r.first_crack_us) ? num(r.first_crack_us) + " us" : std::string("none"))
       << ", " << r.broken_tension << " tension + " << r.broken_shear
       << " shear semi-springs broken, T1-T5 " << r.regions.total(0) << '/' << r.regions.total(1)
       << '/' << r.regions.total(2) << '/' << r.regions.total(3) << '/' << r.regions.total(4)
       << ", " << num(r.wall_s, 3) << " s wall";
  return line.str();
}

void write_study_summaries(const fs::path& out, const std::vector<SceneRow>& rows) {
  const auto cols = summary_columns(rows);
  const fs::path csv_path = out / "summary.csv";
  std::ostringstream csv;
  for (std::size_t c = 0; c < cols.size(); ++c) csv << (c ? "," : "") << cols[c].name;
  csv << '\n';
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) csv << (c ? "," : "") << cols[c].values[r];
    csv << '\n';
  }
  data::write_file_atomically(csv_path, csv.str());

  // Markdown and HTML: one column per scene (the rows are the quantities), as docs/study.md.
  const fs::path md_path = out / "summary.md";
  std::ostringstream md;
  md << "| quantity |";
  for (const auto& r : rows) md << ' ' << r.scene << " |";
  md << "\n|---|";
  for (std::size_t r = 0; r < rows.size(); ++r) md << "---|";
  md << '\n';
  for (std::size_t c = 1; c < cols.size(); ++c) {
    md << "| " << cols[c].name << " |";
    for (const auto& v : cols[c].values) md << ' ' << v << " |";
    md << '\n';
  }
  for (const auto& r : rows) {
    if (!r.message.empty()) md << "\n" << r.scene << ": " << r.message << "\n";
  }
  data::write_file_atomically(md_path, md.str());

  const fs::path html_path = out / "summary.html";
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Kolsky study</title>"
          "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
          "td,th{border:1px solid #999;padding:2px 6px;text-align:right}"
          "th:first-child,td:first-child{text-align:left}</style></head><body>\n"
          "<h1>Kolsky study: the nine scenes of PAPER.md</h1>\n"
          "<p>Regions T1-T5 and quantities: docs/study.md.</p>\n<table>\n<tr><th>quantity</th>";
  for (const auto& r : rows) html << "<th>" << r.scene << "</th>";
  html << "</tr>\n";
  for (std::size_t c = 1; c < cols.size(); ++c) {
    html << "<tr><td>" << cols[c].name << "</td>";
    for (const auto& v : cols[c].values) html << "<td>" << v << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n";
  for (const auto& r : rows) {
    if (!r.message.empty()) html << "<p>" << r.scene << ": " << r.message << "</p>\n";
  }
  html << "</body></html>\n";
  data::write_file_atomically(html_path, html.str());
}

}  // namespace kolsky::pipelines
