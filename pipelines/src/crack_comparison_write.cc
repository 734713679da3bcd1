// /comparison/cracks of the case file (docs/case-file.md): the crack comparison's numbers.
#include <cmath>
#include <cstdint>
#include <limits>

#include "kolsky/pipelines/crack_comparison.h"

namespace kolsky::pipelines {

void write_crack_comparison(const std::filesystem::path& case_path, const CrackComparison& c,
                            const CrackComparisonOptions& o) {
  data::update_case_file(case_path, "/comparison/cracks", [&](data::GroupWriter& g) {
    g.set_attribute("simulation_case", c.simulation_case);
    g.set_attribute("min_length_m", c.min_length_m);
    g.set_attribute("match_distance_m", o.match_distance_m);
    g.set_attribute("path_tolerance_m", o.path_tolerance_m);
    g.set_attribute("opening_tolerance_px", o.opening_tolerance_px);
    g.set_attribute("opening_tolerance_fraction", o.opening_tolerance_fraction);
    g.set_attribute("initiation_tolerance_frames",
                    static_cast<std::int64_t>(o.initiation_tolerance_frames));
    g.set_attribute("detectable_opening_px", o.detectable_opening_px);
    g.set_attribute("agree", static_cast<std::int64_t>(c.agree ? 1 : 0));
    g.set_attribute("message", c.message);
    // Pairs.
    std::vector<std::int64_t> dic_id, sim_id, frame, dic_init_frame, sim_first_frame, pw, ow, iw;
    std::vector<double> time, dsm, dsx, sdm, sdx, dic_init, sim_init, init_diff, open_err;
    // Profiles.
    std::vector<std::int64_t> pr_pair, pr_within;
    std::vector<double> pr_s, pr_x, pr_y, pr_dic, pr_dic_sd, pr_sim, pr_dic_slide, pr_sim_slide;
    for (std::size_t i = 0; i < c.pairs.size(); ++i) {
      const CrackPair& p = c.pairs[i];
      dic_id.push_back(p.dic_crack);
      sim_id.push_back(p.sim_crack);
      frame.push_back(p.frame);
      time.push_back(p.time_s);
      dsm.push_back(p.dic_to_sim_mean_m);
      dsx.push_back(p.dic_to_sim_max_m);
      sdm.push_back(p.sim_to_dic_mean_m);
      sdx.push_back(p.sim_to_dic_max_m);
      dic_init.push_back(p.dic_initiation_s);
      sim_init.push_back(p.sim_initiation_s);
      init_diff.push_back(p.dic_initiation_s - p.sim_initiation_s);
      dic_init_frame.push_back(p.dic_initiation_frame);
      sim_first_frame.push_back(p.sim_first_frame);
      open_err.push_back(p.max_opening_error_px);
      pw.push_back(p.path_within ? 1 : 0);
      ow.push_back(p.opening_within ? 1 : 0);
      iw.push_back(p.initiation_within ? 1 : 0);
      for (const OpeningSample& s : p.profile) {
        pr_pair.push_back(static_cast<std::int64_t>(i));
        pr_s.push_back(s.s_px);
        pr_x.push_back(s.x_px);
        pr_y.push_back(s.y_px);
        pr_dic.push_back(s.dic_opening_px);
        pr_dic_sd.push_back(s.dic_opening_sd_px);
        pr_sim.push_back(s.sim_opening_px);
        pr_dic_slide.push_back(s.dic_sliding_px);
        pr_sim_slide.push_back(s.sim_sliding_px);
        pr_within.push_back(s.within ? 1 : 0);
      }
    }
    g.write("pair_dic_crack", dic_id, "1");
    g.write("pair_sim_crack", sim_id, "1");
    g.write("pair_frame", frame, "1");
    g.write("pair_time_s", time, "s");
    g.write("pair_dic_to_sim_mean_m", dsm, "m");
    g.write("pair_dic_to_sim_max_m", dsx, "m");
    g.write("pair_sim_to_dic_mean_m", sdm, "m");
    g.write("pair_sim_to_dic_max_m", sdx, "m");
    g.write("pair_dic_initiation_s", dic_init, "s");
    g.write("pair_sim_initiation_s", sim_init, "s");
    g.write("pair_initiation_difference_s", init_diff, "s");
    g.write("pair_dic_initiation_frame", dic_init_frame, "1");
    g.write("pair_sim_first_frame", sim_first_frame, "1");
    g.write("pair_max_opening_error_px", open_err, "px");
    g.write("pair_path_within", pw, "1");
    g.write("pair_opening_within", ow, "1");
    g.write("pair_initiation_within", iw, "1");
    g.write("profile_pair", pr_pair, "1");
    g.write("profile_s_px", pr_s, "px");
    g.write("profile_x_px", pr_x, "px");
    g.write("profile_y_px", pr_y, "px");
    g.write("profile_dic_opening_px", pr_dic, "px");
    g.write("profile_dic_opening_sd_px", pr_dic_sd, "px");
    g.write("profile_sim_opening_px", pr_sim, "px");
    g.write("profile_dic_sliding_px", pr_dic_slide, "px");
    g.write("profile_sim_sliding_px", pr_sim_slide, "px");
    g.write("profile_within", pr_within, "1");
    // Simulated cracks and their open edges at the last frame.
    std::vector<std::int64_t> sc_id, sc_first, sc_matched, seg_crack;
    std::vector<double> sc_len, sc_formed, sc_open, sx0, sy0, sx1, sy1;
    for (const SimulatedCrack& s : c.simulated) {
      sc_id.push_back(s.id);
      sc_len.push_back(s.length_m);
      sc_formed.push_back(s.formed_s);
      sc_first.push_back(s.first_frame);
      sc_open.push_back(s.max_opening_px);
      sc_matched.push_back(s.matched ? 1 : 0);
      for (const auto& seg : s.segments_px) {
        seg_crack.push_back(s.id);
        sx0.push_back(seg[0]);
        sy0.push_back(seg[1]);
        sx1.push_back(seg[2]);
        sy1.push_back(seg[3]);
      }
    }
    g.write("sim_crack_id", sc_id, "1");
    g.write("sim_crack_length_m", sc_len, "m");
    g.write("sim_crack_formed_s", sc_formed, "s");
    g.write("sim_crack_first_frame", sc_first, "1");
    g.write("sim_crack_max_opening_px", sc_open, "px");
    g.write("sim_crack_matched", sc_matched, "1");
    g.write("sim_segment_crack", seg_crack, "1");
    g.write("sim_segment_x0_px", sx0, "px");
    g.write("sim_segment_y0_px", sy0, "px");
    g.write("sim_segment_x1_px", sx1, "px");
    g.write("sim_segment_y1_px", sy1, "px");
    std::vector<std::int64_t> ud_id, ud_frame, ud_boundary;
    std::vector<double> ud_near;
    for (const UnmatchedDicCrack& u : c.unmatched_dic) {
      ud_id.push_back(u.id);
      ud_frame.push_back(u.frame);
      ud_boundary.push_back(u.at_boundary ? 1 : 0);
      // NaN: there was no simulated crack at its frame to measure to.
      ud_near.push_back(std::isfinite(u.nearest_mean_m) ? u.nearest_mean_m
                                                        : std::numeric_limits<double>::quiet_NaN());
    }
    g.write("unmatched_dic_crack", ud_id, "1");
    g.write("unmatched_dic_frame", ud_frame, "1");
    g.write("unmatched_dic_nearest_mean_m", ud_near, "m");
    g.write("unmatched_dic_at_boundary", ud_boundary, "1");
    g.set_attribute("boundary_margin_m", o.boundary_margin_m);
  });
}

}  // namespace kolsky::pipelines
