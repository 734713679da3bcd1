#include "kolsky/pipelines/crack_comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "crack_tables.h"
#include "kolsky/data/error.h"
#include "kolsky/data/geometry.h"
#include "kolsky/solver/crack_regions.h"

namespace kolsky::pipelines {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Foot {
  double distance = kInf;
  int segment = -1;
  double lambda = 0.0;  // along the segment, 0 at its first point
};

Foot nearest_on_segments(const std::vector<std::array<double, 4>>& segs, double x, double y) {
  Foot best;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto& s = segs[i];
    const double dx = s[2] - s[0], dy = s[3] - s[1];
    const double len2 = dx * dx + dy * dy;
    const double l =
        len2 > 0 ? std::clamp(((x - s[0]) * dx + (y - s[1]) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(x - s[0] - l * dx, y - s[1] - l * dy);
    if (d < best.distance) best = {d, static_cast<int>(i), l};
  }
  return best;
}

// The frame of the simulation at `time_s` (requested times), within a microsecond's thousandth.
int simulation_frame(const data::CaseReader& r, const std::vector<double>& requested,
                     double time_s) {
  for (std::size_t k = 0; k < requested.size(); ++k) {
    if (std::abs(requested[k] - time_s) <= 1e-9) return static_cast<int>(k);
  }
  throw data::CaseFileError(r.path().string() + ": /simulation/frames/time has no frame at t = " +
                            std::to_string(time_s * 1e6) +
                            " us, a DIC frame's time (run the truth with output at the camera "
                            "frames, as kolsky synth does)");
}

// The simulated side at one DIC frame: the chains open by then and the node displacements.
struct SimulatedFrame {
  std::vector<solver::OpenCrackChain> chains;
  std::vector<double> ux_m, uy_m;
};

}  // namespace

bool CrackComparisonOptions::validate(std::string* error) const {
  auto bad = [&](const char* m) {
    *error = m;
    return false;
  };
  if (!(min_length_m >= 0.0) || !std::isfinite(min_length_m))
    return bad("the minimum crack length must be finite and not negative");
  if (!(match_distance_m > 0.0)) return bad("the match distance must be positive");
  if (!(path_tolerance_m > 0.0)) return bad("the path tolerance must be positive");
  if (!(opening_tolerance_px >= 0.0) || !(opening_tolerance_fraction >= 0.0))
    return bad("the opening tolerances must not be negative");
  if (initiation_tolerance_frames < 0) return bad("the initiation tolerance must not be negative");
  if (!(detectable_opening_px >= 0.0)) return bad("the detectable opening must not be negative");
  if (!(boundary_margin_m >= 0.0)) return bad("the boundary margin must not be negative");
  return true;
}

CrackComparison compare_cracks(const data::CaseReader& dic_case, const data::CaseReader& sim_case,
                               const CrackComparisonOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError("", 0, "crack comparison", error);
  const data::Scenario scenario = data::read_setup(dic_case);
  const data::Camera& cam = scenario.camera;
  const double ps = cam.pixel_size_m;
  auto to_px = [&](double x, double y) {
    return std::array<double, 2>{cam.specimen_centre_px.x + x / ps,
                                 cam.specimen_centre_px.y - y / ps};
  };
  if (!dic_case.exists("/dic/frame_time_s") || dic_case.unit("/dic/frame_time_s") != "s") {
    throw data::CaseFileError(dic_case.path().string() +
                              ": /dic/frame_time_s holds no times (run kolsky dic with "
                              "--frame-times or --case)");
  }
  CrackComparison out;
  out.simulation_case = sim_case.path().string();
  out.frame_time_s = dic_case.read_vector("/dic/frame_time_s");
  out.min_length_m = o.min_length_m > 0.0
                         ? o.min_length_m
                         : 2.0 * data::read_setup(sim_case).mesh.max_element_size_m;
  const std::vector<detail::DicCrack> dic = detail::read_dic_cracks(dic_case);
  const detail::SimulatedMesh mesh = detail::read_simulated_mesh(sim_case);
  const std::vector<double> requested = sim_case.read_vector("/simulation/frames/time");
  const int frames = static_cast<int>(out.frame_time_s.size());
  if (frames == 0) {
    throw data::CaseFileError(dic_case.path().string() + ": /dic holds no deformed frame");
  }

  // The simulated side at each DIC frame that is needed (the last, and each DIC crack's).
  std::vector<SimulatedFrame> at(static_cast<std::size_t>(frames));
  std::vector<bool> loaded(static_cast<std::size_t>(frames), false);
  auto frame_state = [&](int f) -> const SimulatedFrame& {
    auto& s = at[static_cast<std::size_t>(f - 1)];
    if (!loaded[static_cast<std::size_t>(f - 1)]) {
      const int k =
          simulation_frame(sim_case, requested, out.frame_time_s[static_cast<std::size_t>(f - 1)]);
      s.chains = solver::open_crack_chains(mesh.edge_vertices, mesh.edge_length_m, mesh.open_time_s,
                                           mesh.frame_time_s[static_cast<std::size_t>(k)],
                                           out.min_length_m);
      detail::read_simulated_displacement(sim_case, k, &s.ux_m, &s.uy_m);
      loaded[static_cast<std::size_t>(f - 1)] = true;
    }
    return s;
  };
  auto segment_px = [&](int e) {
    const auto& n = mesh.edge_nodes[static_cast<std::size_t>(e)];
    const auto p0 = to_px(mesh.node_x_m[static_cast<std::size_t>(n[0])],
                          mesh.node_y_m[static_cast<std::size_t>(n[0])]);
    const auto p1 = to_px(mesh.node_x_m[static_cast<std::size_t>(n[1])],
                          mesh.node_y_m[static_cast<std::size_t>(n[1])]);
    return std::array<double, 4>{p0[0], p0[1], p1[0], p1[1]};
  };
  // Left-minus-right jump (px) across edge e at `lambda` along it, in the DIC's axes: the left
  // side is the one the normal (nx, ny) (image axes) points into.
  auto jump_px = [&](const SimulatedFrame& s, int e, double lambda, double nx, double ny) {
    const auto& n = mesh.edge_nodes[static_cast<std::size_t>(e)];
    auto u = [&](int i0, int i1) {
      const auto a = static_cast<std::size_t>(n[static_cast<std::size_t>(i0)]);
      const auto b = static_cast<std::size_t>(n[static_cast<std::size_t>(i1)]);
      return std::array<double, 2>{((1 - lambda) * s.ux_m[a] + lambda * s.ux_m[b]) / ps,
                                   -((1 - lambda) * s.uy_m[a] + lambda * s.uy_m[b]) / ps};
    };
    const auto ua = u(0, 1), ub = u(2, 3);
    // Block a's centroid side of the edge.
    const auto& tri =
        mesh.triangles[static_cast<std::size_t>(mesh.edge_blocks[static_cast<std::size_t>(e)][0])];
    double cx = 0, cy = 0;
    for (const int node : tri) {
      const auto p = to_px(mesh.node_x_m[static_cast<std::size_t>(node)],
                           mesh.node_y_m[static_cast<std::size_t>(node)]);
      cx += p[0] / 3;
      cy += p[1] / 3;
    }
    const auto seg = segment_px(e);
    const double side = (cx - seg[0]) * nx + (cy - seg[1]) * ny;
    const double jx = side > 0 ? ua[0] - ub[0] : ub[0] - ua[0];
    const double jy = side > 0 ? ua[1] - ub[1] : ub[1] - ua[1];
    return std::array<double, 2>{jx, jy};
  };

  // Simulated cracks: the chains of the last DIC frame.
  const SimulatedFrame& last = frame_state(frames);
  std::vector<int> crack_of_edge(mesh.edge_length_m.size(), 0);
  for (std::size_t c = 0; c < last.chains.size(); ++c) {
    SimulatedCrack sc;
    sc.id = static_cast<int>(c) + 1;
    sc.length_m = last.chains[c].length_m;
    sc.formed_s = last.chains[c].formed_s;
    sc.first_frame = frames;
    for (int f = 1; f <= frames; ++f) {
      if (out.frame_time_s[static_cast<std::size_t>(f - 1)] >= sc.formed_s) {
        sc.first_frame = f;
        break;
      }
    }
    for (const int e : last.chains[c].edges) {
      crack_of_edge[static_cast<std::size_t>(e)] = sc.id;
      const auto seg = segment_px(e);
      sc.segments_px.push_back(seg);
      const double len = std::hypot(seg[2] - seg[0], seg[3] - seg[1]);
      const double nx = -(seg[3] - seg[1]) / len, ny = (seg[2] - seg[0]) / len;
      const auto j = jump_px(last, e, 0.5, nx, ny);
      sc.max_opening_px = std::max(sc.max_opening_px, j[0] * nx + j[1] * ny);
    }
    out.simulated.push_back(std::move(sc));
  }

  // The specimen's own edges in image px: the flaws' boundaries and the outline.
  std::vector<std::array<double, 4>> edges_px;
  auto add_polygon = [&](const std::vector<data::Point2>& poly) {
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto a = to_px(poly[i].x, poly[i].y);
      const auto b = to_px(poly[(i + 1) % poly.size()].x, poly[(i + 1) % poly.size()].y);
      edges_px.push_back({a[0], a[1], b[0], b[1]});
    }
  };
  add_polygon(data::outline_polygon(scenario.specimen.outline, 0.01 * ps));
  for (const auto& flaw : scenario.specimen.flaws) add_polygon(data::flaw_polygon(flaw, 0.01 * ps));
  auto at_boundary = [&](const detail::DicCrack& d) {
    std::size_t near = 0;
    for (const auto& v : d.path) {
      near += nearest_on_segments(edges_px, v.x_px, v.y_px).distance * ps <= o.boundary_margin_m;
    }
    return 2 * near >= d.path.size();
  };

  // Candidate pairs: each DIC crack against the simulated cracks at its own frame.
  struct Candidate {
    double mean_px;
    std::size_t dic;
    int sim;
  };
  std::vector<Candidate> candidates;
  for (std::size_t d = 0; d < dic.size(); ++d) {
    const SimulatedFrame& s = frame_state(dic[d].frame);
    double best = kInf;
    int best_id = 0;
    for (const auto& chain : s.chains) {
      std::vector<std::array<double, 4>> segs;
      for (const int e : chain.edges) segs.push_back(segment_px(e));
      double sum = 0;
      for (const auto& v : dic[d].path) sum += nearest_on_segments(segs, v.x_px, v.y_px).distance;
      const double mean = sum / static_cast<double>(dic[d].path.size());
      if (mean < best) {
        best = mean;
        best_id = crack_of_edge[static_cast<std::size_t>(chain.edges.front())];
      }
    }
    candidates.push_back({best, d, best_id});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.mean_px < b.mean_px; });
  std::ostringstream why;
  int failures = 0;
  auto note = [&](const std::string& s) {
    if (failures++ < 6) why << (failures > 1 ? "; " : "") << s;
  };
  for (const Candidate& c : candidates) {
    const detail::DicCrack& d = dic[c.dic];
    SimulatedCrack* sim = c.sim > 0 ? &out.simulated[static_cast<std::size_t>(c.sim - 1)] : nullptr;
    if (at_boundary(d)) {
      out.unmatched_dic.push_back({d.id, d.frame, c.mean_px * ps, true});
      continue;
    }
    if (!sim || sim->matched || c.mean_px * ps > o.match_distance_m) {
      out.unmatched_dic.push_back({d.id, d.frame, c.mean_px * ps, false});
      note("DIC crack " + std::to_string(d.id) + " matches no simulated crack");
      continue;
    }
    sim->matched = true;
    CrackPair p;
    p.dic_crack = d.id;
    p.sim_crack = sim->id;
    p.frame = d.frame;
    p.time_s = out.frame_time_s[static_cast<std::size_t>(d.frame - 1)];
    const SimulatedFrame& s = frame_state(d.frame);
    std::vector<int> edges;  // the simulated crack's edges open at this frame
    for (const auto& chain : s.chains) {
      if (crack_of_edge[static_cast<std::size_t>(chain.edges.front())] != sim->id) continue;
      edges.insert(edges.end(), chain.edges.begin(), chain.edges.end());
    }
    std::vector<std::array<double, 4>> segs;
    for (const int e : edges) segs.push_back(segment_px(e));
    // DIC to simulation, and the opening profile.
    double sum = 0, s_px = 0;
    for (std::size_t i = 0; i < d.path.size(); ++i) {
      const detail::DicVertex& v = d.path[i];
      if (i > 0) s_px += std::hypot(v.x_px - d.path[i - 1].x_px, v.y_px - d.path[i - 1].y_px);
      const Foot f = nearest_on_segments(segs, v.x_px, v.y_px);
      sum += f.distance;
      p.dic_to_sim_max_m = std::max(p.dic_to_sim_max_m, f.distance * ps);
      if (!v.measured || f.segment < 0) continue;
      const double nx = -v.tangent_y, ny = v.tangent_x;
      const auto j = jump_px(s, edges[static_cast<std::size_t>(f.segment)], f.lambda, nx, ny);
      OpeningSample os;
      os.s_px = s_px;
      os.x_px = v.x_px;
      os.y_px = v.y_px;
      os.dic_opening_px = v.opening_px;
      os.dic_opening_sd_px = v.opening_sd_px;
      os.dic_sliding_px = v.sliding_px;
      os.sim_opening_px = j[0] * nx + j[1] * ny;
      os.sim_sliding_px = j[0] * v.tangent_x + j[1] * v.tangent_y;
      const double err = std::abs(os.dic_opening_px - os.sim_opening_px);
      os.within = err <= o.opening_tolerance_px +
                             o.opening_tolerance_fraction * std::abs(os.sim_opening_px);
      p.max_opening_error_px = std::max(p.max_opening_error_px, err);
      p.profile.push_back(os);
    }
    p.dic_to_sim_mean_m = sum / static_cast<double>(d.path.size()) * ps;
    // Simulation to DIC: points every half pixel along the simulated edges.
    std::vector<std::array<double, 4>> dic_segs;
    for (std::size_t i = 0; i + 1 < d.path.size(); ++i) {
      dic_segs.push_back({d.path[i].x_px, d.path[i].y_px, d.path[i + 1].x_px, d.path[i + 1].y_px});
    }
    if (dic_segs.empty())
      dic_segs.push_back({d.path[0].x_px, d.path[0].y_px, d.path[0].x_px, d.path[0].y_px});
    double back_sum = 0;
    int back_n = 0;
    for (const auto& sg : segs) {
      const int steps =
          std::max(1, static_cast<int>(std::ceil(2.0 * std::hypot(sg[2] - sg[0], sg[3] - sg[1]))));
      for (int k = 0; k <= steps; ++k) {
        const double l = static_cast<double>(k) / steps;
        const double dist =
            nearest_on_segments(dic_segs, sg[0] + l * (sg[2] - sg[0]), sg[1] + l * (sg[3] - sg[1]))
                .distance;
        back_sum += dist;
        ++back_n;
        p.sim_to_dic_max_m = std::max(p.sim_to_dic_max_m, dist * ps);
      }
    }
    p.sim_to_dic_mean_m = back_n > 0 ? back_sum / back_n * ps : kNaN;
    p.dic_initiation_s = d.initiation_s;
    p.dic_initiation_frame = d.initiation_frame;
    p.sim_initiation_s = sim->formed_s;
    p.sim_first_frame = sim->first_frame;
    p.path_within = p.dic_to_sim_max_m <= o.path_tolerance_m;
    p.opening_within =
        !p.profile.empty() && std::all_of(p.profile.begin(), p.profile.end(),
                                          [](const OpeningSample& q) { return q.within; });
    p.initiation_within =
        p.dic_initiation_frame > 0 &&
        std::abs(p.dic_initiation_frame - p.sim_first_frame) <= o.initiation_tolerance_frames;
    const std::string name =
        "DIC crack " + std::to_string(d.id) + " / simulated " + std::to_string(sim->id);
    if (!p.path_within)
      note(name + ": path " + std::to_string(p.dic_to_sim_max_m * 1e3) + " mm off");
    if (!p.opening_within)
      note(name + ": openings off by up to " + std::to_string(p.max_opening_error_px) + " px");
    if (!p.initiation_within) {
      note(name + ": initiation at frame " + std::to_string(p.dic_initiation_frame) + " against " +
           std::to_string(p.sim_first_frame));
    }
    out.pairs.push_back(std::move(p));
  }
  std::sort(out.pairs.begin(), out.pairs.end(),
            [](const CrackPair& a, const CrackPair& b) { return a.dic_crack < b.dic_crack; });
  for (const SimulatedCrack& sc : out.simulated) {
    if (sc.matched) continue;
    out.unmatched_sim.push_back(sc.id);
    if (sc.max_opening_px >= o.detectable_opening_px) {
      note("simulated crack " + std::to_string(sc.id) + " (opening " +
           std::to_string(sc.max_opening_px) + " px) was not found by DIC");
    }
  }
  if (out.pairs.empty()) note("no pair of cracks to compare");
  out.agree = failures == 0;
  out.message = out.agree ? "all " + std::to_string(out.pairs.size()) +
                                " matched cracks within the targets (paths, openings, initiation)"
                          : why.str() + (failures > 6 ? "; ..." : "");
  return out;
}

}  // namespace kolsky::pipelines
