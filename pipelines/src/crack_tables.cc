#include "crack_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "kolsky/data/error.h"

namespace kolsky::pipelines::detail {
namespace {

[[noreturn]] void fail(const data::CaseReader& r, const std::string& what) {
  throw data::CaseFileError(r.path().string() + ": " + what);
}

void require(const data::CaseReader& r, const std::string& path, const std::string& why) {
  if (!r.exists(path)) fail(r, path + " is missing (" + why + ")");
}

}  // namespace

SimulatedMesh read_simulated_mesh(const data::CaseReader& r) {
  const std::string why =
      "the truth's crack record: a run with fracture, kolsky simulate "
      "--fracture or kolsky synth --fracture --truth";
  for (const char* p :
       {"/simulation/mesh/nodes", "/simulation/mesh/triangles", "/simulation/mesh/node_vertex",
        "/simulation/springs/edge_blocks", "/simulation/springs/edge_length",
        "/simulation/springs/open_time", "/simulation/frames/sample_time"}) {
    require(r, p, why);
  }
  SimulatedMesh m;
  const data::RowMatrixXd nodes = r.read_matrix("/simulation/mesh/nodes");
  const data::RowMatrixXi tri = r.read_int_matrix("/simulation/mesh/triangles");
  const std::vector<std::int64_t> node_vertex = r.read_int_vector("/simulation/mesh/node_vertex");
  const data::RowMatrixXi eb = r.read_int_matrix("/simulation/springs/edge_blocks");
  m.edge_length_m = r.read_vector("/simulation/springs/edge_length");
  m.open_time_s = r.read_vector("/simulation/springs/open_time");
  m.frame_time_s = r.read_vector("/simulation/frames/sample_time");
  const auto n = static_cast<std::size_t>(nodes.rows());
  if (nodes.cols() != 2 || tri.cols() != 3 || node_vertex.size() != n ||
      static_cast<std::size_t>(tri.rows()) * 3 != n || eb.cols() != 2 ||
      m.edge_length_m.size() != static_cast<std::size_t>(eb.rows()) ||
      m.open_time_s.size() != 2 * m.edge_length_m.size()) {
    fail(r, "/simulation/mesh and /simulation/springs disagree in size");
  }
  for (std::size_t i = 0; i < n; ++i) {
    m.node_x_m.push_back(nodes(static_cast<Eigen::Index>(i), 0));
    m.node_y_m.push_back(nodes(static_cast<Eigen::Index>(i), 1));
  }
  const auto blocks = static_cast<int>(tri.rows());
  for (int b = 0; b < blocks; ++b) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      t[k] = static_cast<int>(tri(b, k));
      if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= n)
        fail(r, "/simulation/mesh/triangles holds a node out of range");
    }
    m.triangles.push_back(t);
  }
  // Each edge's two mesh vertices: those its two blocks share, with each block's copy there.
  for (Eigen::Index e = 0; e < eb.rows(); ++e) {
    const int a = static_cast<int>(eb(e, 0)), b = static_cast<int>(eb(e, 1));
    if (a < 0 || b < 0 || a >= blocks || b >= blocks)
      fail(r, "/simulation/springs/edge_blocks holds a block out of range");
    std::array<int, 2> v{-1, -1};
    std::array<int, 4> copies{-1, -1, -1, -1};
    int found = 0;
    for (int i = 0; i < 3 && found < 2; ++i) {
      const int na = m.triangles[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)];
      for (int j = 0; j < 3; ++j) {
        const int nb = m.triangles[static_cast<std::size_t>(b)][static_cast<std::size_t>(j)];
        if (node_vertex[static_cast<std::size_t>(na)] != node_vertex[static_cast<std::size_t>(nb)])
          continue;
        v[static_cast<std::size_t>(found)] =
            static_cast<int>(node_vertex[static_cast<std::size_t>(na)]);
        copies[static_cast<std::size_t>(found)] = na;
        copies[static_cast<std::size_t>(2 + found)] = nb;
        ++found;
        break;
      }
    }
    if (found != 2) {
      fail(r, "edge " + std::to_string(e) +
                  " of /simulation/springs/edge_blocks: its blocks do "
                  "not share two mesh vertices");
    }
    m.edge_blocks.push_back({a, b});
    m.edge_vertices.push_back(v);
    m.edge_nodes.push_back(copies);
  }
  return m;
}

void read_simulated_displacement(const data::CaseReader& r, int frame, std::vector<double>* ux,
                                 std::vector<double>* uy) {
  char name[64];
  std::snprintf(name, sizeof name, "/simulation/frames/%04d/displacement", frame);
  require(r, name, "the frame's node displacements");
  const data::RowMatrixXd u = r.read_matrix(name);
  if (u.cols() != 2) fail(r, std::string(name) + " is not n x 2");
  ux->resize(static_cast<std::size_t>(u.rows()));
  uy->resize(static_cast<std::size_t>(u.rows()));
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    (*ux)[static_cast<std::size_t>(i)] = u(i, 0);
    (*uy)[static_cast<std::size_t>(i)] = u(i, 1);
  }
}

std::vector<DicCrack> read_dic_cracks(const data::CaseReader& r) {
  const std::string why = "the cracks kolsky dic measures (docs/dic.md 9c)";
  const std::string g = "/dic/cracks/";
  for (const char* p :
       {"crack_id", "crack_initiation_frame", "crack_initiation_time_s", "vertex_frame",
        "vertex_crack", "vertex_index", "vertex_x_px", "vertex_y_px", "vertex_tangent_x",
        "vertex_tangent_y", "vertex_measured", "opening_px", "opening_sd_px", "sliding_px"}) {
    require(r, g + p, why);
  }
  const auto id = r.read_int_vector(g + "crack_id");
  const auto init_frame = r.read_vector(g + "crack_initiation_frame");
  const auto init_time = r.read_vector(g + "crack_initiation_time_s");
  const auto v_frame = r.read_int_vector(g + "vertex_frame");
  const auto v_crack = r.read_int_vector(g + "vertex_crack");
  const auto v_index = r.read_int_vector(g + "vertex_index");
  const auto x = r.read_vector(g + "vertex_x_px"), y = r.read_vector(g + "vertex_y_px");
  const auto tx = r.read_vector(g + "vertex_tangent_x"), ty = r.read_vector(g + "vertex_tangent_y");
  const auto measured = r.read_int_vector(g + "vertex_measured");
  const auto open = r.read_vector(g + "opening_px"), open_sd = r.read_vector(g + "opening_sd_px");
  const auto slide = r.read_vector(g + "sliding_px");
  const std::size_t nv = v_frame.size();
  if (init_frame.size() != id.size() || init_time.size() != id.size() || v_crack.size() != nv ||
      v_index.size() != nv || x.size() != nv || y.size() != nv || tx.size() != nv ||
      ty.size() != nv || measured.size() != nv || open.size() != nv || open_sd.size() != nv ||
      slide.size() != nv) {
    fail(r, "the tables of /dic/cracks disagree in length");
  }
  std::map<std::int64_t, DicCrack> by_id;
  for (std::size_t c = 0; c < id.size(); ++c) {
    DicCrack d;
    d.id = static_cast<int>(id[c]);
    d.initiation_frame = std::isfinite(init_frame[c]) ? static_cast<int>(init_frame[c]) : 0;
    d.initiation_s = init_time[c];
    by_id[id[c]] = d;
  }
  for (std::size_t i = 0; i < nv; ++i) {
    const auto it = by_id.find(v_crack[i]);
    if (it == by_id.end()) fail(r, "/dic/cracks/vertex_crack names a crack not in crack_id");
    it->second.frame = std::max(it->second.frame, static_cast<int>(v_frame[i]));
  }
  for (std::size_t i = 0; i < nv; ++i) {
    DicCrack& d = by_id[v_crack[i]];
    if (static_cast<int>(v_frame[i]) != d.frame) continue;
    const auto k = static_cast<std::size_t>(v_index[i]);
    if (d.path.size() <= k) d.path.resize(k + 1);
    DicVertex& v = d.path[k];
    v.x_px = x[i];
    v.y_px = y[i];
    v.tangent_x = tx[i];
    v.tangent_y = ty[i];
    v.measured = measured[i] != 0 && std::isfinite(open[i]);
    v.opening_px = open[i];
    v.opening_sd_px = open_sd[i];
    v.sliding_px = slide[i];
  }
  std::vector<DicCrack> out;
  for (auto& [k, d] : by_id) {
    if (!d.path.empty()) out.push_back(std::move(d));
  }
  return out;
}

}  // namespace kolsky::pipelines::detail
