// Report section: the cracks DIC measured against the simulation's open cracks
// (/comparison/cracks, written by `kolsky compare-cracks`; crack_comparison.h). Overlay over the
// camera frame in the reference image's pixels: the simulated open edges of the last DIC frame
// (orange) and the DIC paths (cyan, each at the last frame it was seen); then the table of pairs
// and the unmatched cracks of either side.
#include <algorithm>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "report_builder.h"

namespace kolsky::pipelines::detail {

void report_crack_comparison(const data::CaseReader& reader, ReportBuilder& out) {
  out.section("crack-comparison", "Cracks: DIC against the simulation");
  const std::string g = "/comparison/cracks";
  if (!reader.exists(g + "/pair_dic_crack") || !reader.exists("/setup/scenario_toml")) {
    out.missing(
        "/comparison/cracks: DIC's cracks against a simulation's open cracks (kolsky "
        "compare-cracks CASE --simulation TRUTH)");
    out.paragraph("No crack comparison to show.");
    return;
  }
  const data::Scenario s = data::read_setup(reader);
  const auto& cam = s.camera;
  const Background bg = camera_background(reader, s);
  std::vector<unsigned char> png;
  cv::imencode(".png", bg.grey, png);
  const double stroke = std::max(1.0, cam.width_px / 400.0);
  std::string overlay;
  const auto x0 = reader.read_vector(g + "/sim_segment_x0_px");
  const auto y0 = reader.read_vector(g + "/sim_segment_y0_px");
  const auto x1 = reader.read_vector(g + "/sim_segment_x1_px");
  const auto y1 = reader.read_vector(g + "/sim_segment_y1_px");
  for (std::size_t i = 0; i < x0.size() && i < y0.size() && i < x1.size() && i < y1.size(); ++i) {
    overlay += "<line class=\"sim-crack\" x1=\"" + format_number(x0[i], 6) + "\" y1=\"" +
               format_number(y0[i], 6) + "\" x2=\"" + format_number(x1[i], 6) + "\" y2=\"" +
               format_number(y1[i], 6) + "\" stroke=\"#ff8c00\" stroke-width=\"" +
               format_number(1.6 * stroke) + "\" stroke-linecap=\"round\"/>\n";
  }
  // DIC paths, each at its last frame.
  int dic_paths = 0;
  if (reader.exists("/dic/cracks/vertex_crack")) {
    const auto vc = reader.read_int_vector("/dic/cracks/vertex_crack");
    const auto vf = reader.read_int_vector("/dic/cracks/vertex_frame");
    const auto vx = reader.read_vector("/dic/cracks/vertex_x_px");
    const auto vy = reader.read_vector("/dic/cracks/vertex_y_px");
    std::map<std::int64_t, std::int64_t> last;
    for (std::size_t i = 0; i < vc.size(); ++i) last[vc[i]] = std::max(last[vc[i]], vf[i]);
    for (const auto& [crack, frame] : last) {
      std::string points;
      for (std::size_t i = 0; i < vc.size(); ++i) {
        if (vc[i] == crack && vf[i] == frame)
          points += format_number(vx[i], 6) + "," + format_number(vy[i], 6) + " ";
      }
      overlay += "<polyline class=\"dic-crack\" data-crack=\"" + std::to_string(crack) +
                 "\" points=\"" + points + "\" fill=\"none\" stroke=\"#00c8ff\" stroke-width=\"" +
                 format_number(stroke) + "\"/>\n";
      ++dic_paths;
    }
  }
  const double legend = std::max(14.0, cam.height_px / 40.0);
  overlay += "<rect x=\"8\" y=\"8\" width=\"" + format_number(legend * 14) + "\" height=\"" +
             format_number(legend * 2.6) + "\" fill=\"white\" fill-opacity=\"0.8\"/>";
  overlay += "<text x=\"14\" y=\"" + format_number(8 + legend * 1.1) + "\" font-size=\"" +
             format_number(legend) + "\" fill=\"#d07000\">simulated open cracks</text>";
  overlay += "<text x=\"14\" y=\"" + format_number(8 + legend * 2.3) + "\" font-size=\"" +
             format_number(legend) + "\" fill=\"#0090c0\">DIC crack paths</text>\n";
  const bool agree = reader.attribute_int(g, "agree") != 0;
  out.paragraph(
      std::string(agree ? "Agree" : "Disagree") + ": " +
      html_escape(reader.attribute_string(g, "message")) + ". Simulated cracks from " +
      html_escape(reader.attribute_string(g, "simulation_case")) + " (open cracks at least " +
      format_number(reader.attribute_double(g, "min_length_m") * 1e3) +
      " mm long), targets: paths within " +
      format_number(reader.attribute_double(g, "path_tolerance_m") * 1e3) +
      " mm, openings within " + format_number(reader.attribute_double(g, "opening_tolerance_px")) +
      " px + " + format_number(100 * reader.attribute_double(g, "opening_tolerance_fraction")) +
      " %, initiation within " +
      std::to_string(reader.attribute_int(g, "initiation_tolerance_frames")) +
      " frame(s) (docs/dic.md 9d).");
  out.overlay_figure("crack_comparison", png, cam.width_px, cam.height_px, overlay,
                     "Simulated open cracks of the last DIC frame (orange, reference positions) "
                     "and the " +
                         std::to_string(dic_paths) +
                         " DIC crack paths (cyan, each at its last frame) over " + bg.what + ".");
  const auto dic = reader.read_int_vector(g + "/pair_dic_crack");
  const auto sim = reader.read_int_vector(g + "/pair_sim_crack");
  const auto frame = reader.read_int_vector(g + "/pair_frame");
  const auto dm = reader.read_vector(g + "/pair_dic_to_sim_mean_m");
  const auto dx = reader.read_vector(g + "/pair_dic_to_sim_max_m");
  const auto sm = reader.read_vector(g + "/pair_sim_to_dic_mean_m");
  const auto sx = reader.read_vector(g + "/pair_sim_to_dic_max_m");
  const auto di = reader.read_vector(g + "/pair_dic_initiation_s");
  const auto si = reader.read_vector(g + "/pair_sim_initiation_s");
  const auto oe = reader.read_vector(g + "/pair_max_opening_error_px");
  const auto pw = reader.read_int_vector(g + "/pair_path_within");
  const auto ow = reader.read_int_vector(g + "/pair_opening_within");
  const auto iw = reader.read_int_vector(g + "/pair_initiation_within");
  auto yes = [](std::int64_t v) { return std::string(v ? "yes" : "no"); };
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < dic.size(); ++i) {
    rows.push_back({std::to_string(dic[i]), std::to_string(sim[i]), std::to_string(frame[i]),
                    format_number(dm[i] * 1e3) + " / " + format_number(dx[i] * 1e3),
                    format_number(sm[i] * 1e3) + " / " + format_number(sx[i] * 1e3),
                    format_number(di[i] * 1e6) + " / " + format_number(si[i] * 1e6),
                    format_number((di[i] - si[i]) * 1e6), format_number(oe[i]),
                    yes(pw[i]) + " / " + yes(ow[i]) + " / " + yes(iw[i])});
  }
  out.table({"DIC crack", "simulated crack", "frame", "DIC to sim. mean / max (mm)",
             "sim. to DIC mean / max (mm)", "initiation DIC / sim. (us)", "difference (us)",
             "largest opening error (px)", "within: path / opening / initiation"},
            rows);
  const auto ud = reader.read_int_vector(g + "/unmatched_dic_crack");
  const auto ub = reader.read_int_vector(g + "/unmatched_dic_at_boundary");
  const auto sc = reader.read_int_vector(g + "/sim_crack_id");
  const auto sm_matched = reader.read_int_vector(g + "/sim_crack_matched");
  const auto sl = reader.read_vector(g + "/sim_crack_length_m");
  const auto so = reader.read_vector(g + "/sim_crack_max_opening_px");
  std::string dic_list, boundary_list, sim_list;
  for (std::size_t i = 0; i < ud.size(); ++i)
    (ub[i] ? boundary_list : dic_list) += (std::to_string(ud[i]) + " ");
  for (std::size_t i = 0; i < sc.size(); ++i) {
    if (!sm_matched[i]) {
      sim_list += std::to_string(sc[i]) + " (" + format_number(sl[i] * 1e3) + " mm, " +
                  format_number(so[i]) + " px) ";
    }
  }
  out.paragraph("Unmatched DIC cracks: " + (dic_list.empty() ? "none" : html_escape(dic_list)) +
                ". Along a flaw or the outline (not compared): " +
                (boundary_list.empty() ? "none" : html_escape(boundary_list)) +
                ". Unmatched simulated cracks (length, largest opening): " +
                (sim_list.empty() ? "none" : html_escape(sim_list)) + ".");
}

}  // namespace kolsky::pipelines::detail
