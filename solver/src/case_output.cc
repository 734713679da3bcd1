#include "kolsky/solver/case_output.h"

#include <cstdio>
#include <string>

#include "kolsky/data/case_transaction.h"
#include "kolsky/data/xdmf.h"

namespace kolsky::solver {
namespace {

using data::RowMatrixXd;
using data::RowMatrixXi;

RowMatrixXd pairs(const std::vector<double>& x, const std::vector<double>& y) {
  RowMatrixXd m(static_cast<Eigen::Index>(x.size()), 2);
  for (std::size_t i = 0; i < x.size(); ++i) {
    m(i, 0) = x[i];
    m(i, 1) = y[i];
  }
  return m;
}

std::string frame_name(std::size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu", k);
  return name;
}

void write_mesh(data::GroupWriter& sim, const Mesh& mesh, const Model& model) {
  data::GroupWriter g = sim.subgroup("mesh");
  g.write("nodes", pairs(model.x0, model.y0), "m");
  RowMatrixXi tri(model.num_blocks, 3);
  for (int b = 0; b < model.num_blocks; ++b) {
    for (int i = 0; i < 3; ++i) tri(b, i) = 3 * b + i;
  }
  g.write("triangles", tri, "1");
  RowMatrixXd vertices(static_cast<Eigen::Index>(mesh.vertices.size()), 2);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    vertices(v, 0) = mesh.vertices[v].x;
    vertices(v, 1) = mesh.vertices[v].y;
  }
  g.write("vertices", vertices, "m");
  RowMatrixXi vt(static_cast<Eigen::Index>(mesh.triangles.size()), 3);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int i = 0; i < 3; ++i) vt(t, i) = mesh.triangles[t][i];
  }
  g.write("vertex_triangles", vt, "1");
  g.write("node_vertex", std::vector<std::int64_t>(model.vertex.begin(), model.vertex.end()), "1");
  RowMatrixXi edges(static_cast<Eigen::Index>(mesh.boundary_edges.size()), 2);
  std::vector<std::int64_t> tags;
  for (std::size_t e = 0; e < mesh.boundary_edges.size(); ++e) {
    edges(e, 0) = mesh.boundary_edges[e].a;
    edges(e, 1) = mesh.boundary_edges[e].b;
    tags.push_back(static_cast<std::int64_t>(mesh.boundary_edges[e].tag));
  }
  g.write("boundary_edges", edges, "1");
  g.write("boundary_tags", tags, "1");
  g.set_attribute("boundary_tag_names",
                  std::string("0 flaw, 1 outline, 2 incident_end, 3 transmitted_end"));
  g.set_attribute("thickness_m", model.thickness_m);
  g.set_attribute(
      "plane",
      std::string(model.plane == data::PlaneModel::plane_stress ? "plane_stress" : "plane_strain"));

  data::GroupWriter s = sim.subgroup("springs");
  RowMatrixXi eb(model.num_edges, 2);
  for (int e = 0; e < model.num_edges; ++e) {
    eb(e, 0) = model.edge_block_a[e];
    eb(e, 1) = model.edge_block_b[e];
  }
  s.write("edge_blocks", eb, "1");
  s.write("edge_length", model.edge_length, "m");
  s.write("normal", pairs(model.edge_nx, model.edge_ny), "1");
  s.write("kn", model.spring_kn, "N/m");
  s.write("ks", model.spring_ks, "N/m");
  s.set_attribute("semi_spring_fraction", model.semi_spring_fraction);
}

// Per block: the fraction of the semi-springs on its shared edges for which `counts(spring)`
// holds (0 when it has none).
template <typename Counts>
std::vector<double> spring_fraction(const Model& model, Counts counts) {
  std::vector<double> fraction(model.num_blocks, 0.0), count(model.num_blocks, 0.0);
  for (int e = 0; e < model.num_edges; ++e) {
    for (int k = 0; k < 2; ++k) {
      const double b = counts(2 * e + k) ? 1.0 : 0.0;
      for (const int blk : {model.edge_block_a[e], model.edge_block_b[e]}) {
        fraction[blk] += b;
        count[blk] += 1.0;
      }
    }
  }
  for (int b = 0; b < model.num_blocks; ++b) {
    if (count[b] > 0.0) fraction[b] /= count[b];
  }
  return fraction;
}

// The broken fraction: semi-springs that met the breaking rule (cohesive or open), the cell
// field ParaView shows as cracks.
std::vector<double> broken_fraction(const Model& model, const std::vector<std::uint8_t>& intact) {
  if (intact.size() != static_cast<std::size_t>(model.num_springs())) {
    return std::vector<double>(model.num_blocks, 0.0);
  }
  return spring_fraction(model, [&](int sp) { return intact[sp] == 0; });
}

// The open fraction at time t: semi-springs with no cohesion left (weight 0 at or before t),
// the cracks that have opened.
std::vector<double> open_fraction(const Model& model, const std::vector<double>& open_time_s,
                                  double t) {
  if (open_time_s.size() != static_cast<std::size_t>(model.num_springs())) {
    return std::vector<double>(model.num_blocks, 0.0);
  }
  return spring_fraction(model, [&](int sp) { return open_time_s[sp] <= t; });
}

void write_cracks(data::GroupWriter& sim, const SimulationResult& r) {
  data::GroupWriter g = sim.subgroup("cracks");
  std::vector<std::int64_t> spring, mode;
  std::vector<double> time, sn, tau, p, energy;
  RowMatrixXd position(static_cast<Eigen::Index>(r.cracks.size()), 2);
  for (std::size_t i = 0; i < r.cracks.size(); ++i) {
    const CrackEvent& c = r.cracks[i];
    spring.push_back(c.spring);
    mode.push_back(static_cast<std::int64_t>(c.mode));
    time.push_back(c.time_s);
    position(static_cast<Eigen::Index>(i), 0) = c.x_m;
    position(static_cast<Eigen::Index>(i), 1) = c.y_m;
    sn.push_back(c.normal_stress_Pa);
    tau.push_back(c.shear_stress_Pa);
    p.push_back(c.pressure_Pa);
    energy.push_back(c.energy_J);
  }
  g.write("spring", spring, "1");
  g.write("time", time, "s");
  g.write("position", position, "m");
  g.write("mode", mode, "1");
  g.write("normal_stress", sn, "Pa");
  g.write("shear_stress", tau, "Pa");
  g.write("pressure", p, "Pa");
  g.write("energy", energy, "J");
  g.set_attribute("mode_names", std::string("1 tension, 2 shear"));
  g.set_attribute("count", static_cast<std::int64_t>(r.cracks.size()));
}

}  // namespace

SimulationOptions scenario_simulation_options(const data::Scenario& scenario) {
  SimulationOptions o;
  o.end_time_s = scenario.output.end_time_s;
  o.output_times_s = data::output_times_s(scenario);
  o.gauge_sample_interval_s = scenario.output.gauge_sample_interval_s;
  o.incident.mode = PlatenMode::bar;
  o.transmitted.mode = PlatenMode::bar;
  o.intact_interfaces = scenario.intact_interfaces;
  o.breaking_traction = scenario.breaking_traction;
  o.corotational_blocks = scenario.block_kinematics == data::BlockKinematics::corotational;
  return o;
}

void write_mesh_case(const std::filesystem::path& case_path, const Mesh& mesh, const Model& model) {
  data::CaseTransaction transaction(case_path);
  write_mesh_case(transaction, mesh, model);
  transaction.commit();
}

void write_mesh_case(data::CaseTransaction& transaction, const Mesh& mesh, const Model& model) {
  transaction.replace("/simulation", [&](data::GroupWriter& sim) {
    sim.set_attribute("content", std::string("mesh"));
    write_mesh(sim, mesh, model);
  });
}

void write_simulation_case(const std::filesystem::path& case_path, const Mesh& mesh,
                           const Model& model, const SimulationResult& r) {
  data::CaseTransaction transaction(case_path);
  write_simulation_case(transaction, mesh, model, r);
  transaction.commit();
}

void write_simulation_case(data::CaseTransaction& transaction, const Mesh& mesh, const Model& model,
                           const SimulationResult& r) {
  transaction.replace("/simulation", [&](data::GroupWriter& sim) {
    sim.set_attribute("content", std::string("simulation"));
    sim.set_attribute("time_step_s", r.time_step_s);
    sim.set_attribute("stable_limit_s", r.stable.limit_s);
    sim.set_attribute("steps", static_cast<std::int64_t>(r.steps));
    sim.set_attribute("end_time_s", r.end_time_s);
    sim.set_attribute("termination",
                      std::string(r.ok()                                      ? "finished"
                                  : r.termination == Termination::interrupted ? "interrupted"
                                                                              : "stopped"));
    sim.set_attribute("message", r.message);
    write_mesh(sim, mesh, model);
    std::vector<std::int64_t> intact(r.spring_intact.begin(), r.spring_intact.end());
    data::GroupWriter springs = sim.subgroup("springs");
    springs.write("intact", intact, "1");
    if (!r.spring_weight.empty() && r.spring_open_time_s.size() == r.spring_weight.size()) {
      springs.write("weight", std::vector<double>(r.spring_weight.begin(), r.spring_weight.end()),
                    "1");
      springs.write("open_time", r.spring_open_time_s, "s");
    }

    data::GroupWriter frames = sim.subgroup("frames");
    std::vector<double> times, samples;
    data::GroupWriter energy = sim.subgroup("energy");
    std::vector<double> ek, eb, es, ec, ew, ed, ef, efr;
    for (std::size_t k = 0; k < r.frames.size(); ++k) {
      const Frame& f = r.frames[k];
      times.push_back(f.requested_time_s);
      samples.push_back(f.time_s);
      data::GroupWriter g = frames.subgroup(frame_name(k));
      g.set_attribute("time_s", f.requested_time_s);
      g.set_attribute("sample_time_s", f.time_s);
      g.set_attribute("step", static_cast<std::int64_t>(f.step));
      g.write("displacement", pairs(f.ux, f.uy), "m");
      g.write("velocity", pairs(f.vx, f.vy), "m/s");
      RowMatrixXd stress(model.num_blocks, 3);
      for (int b = 0; b < model.num_blocks; ++b) {
        stress(b, 0) = f.sxx[b];
        stress(b, 1) = f.syy[b];
        stress(b, 2) = f.sxy[b];
      }
      g.write("stress", stress, "Pa");
      g.write("broken", broken_fraction(model, f.spring_intact), "1");
      g.write("open", open_fraction(model, r.spring_open_time_s, f.time_s), "1");
      ek.push_back(f.energy.kinetic_J);
      eb.push_back(f.energy.block_strain_J);
      es.push_back(f.energy.spring_J);
      ec.push_back(f.energy.contact_J);
      ew.push_back(f.energy.work_bars_J);
      ed.push_back(f.energy.damping_J);
      ef.push_back(f.energy.fracture_J);
      efr.push_back(f.energy.friction_J);
    }
    frames.write("time", times, "s");
    frames.write("sample_time", samples, "s");
    energy.write("time", samples, "s");
    energy.write("kinetic", ek, "J");
    energy.write("block_strain", eb, "J");
    energy.write("spring", es, "J");
    energy.write("contact", ec, "J");
    energy.write("work_bars", ew, "J");
    energy.write("damping", ed, "J");
    energy.write("fracture", ef, "J");
    energy.write("friction", efr, "J");
    write_cracks(sim, r);

    data::GroupWriter gauges = sim.subgroup("gauges");
    std::vector<double> gi, gt;
    for (double v : r.gauges.incident_gauge) gi.push_back(-v);
    for (double v : r.gauges.transmitted_gauge) gt.push_back(-v);
    gauges.write("time", r.gauges.time_s, "s");
    gauges.write("incident", gi, "1");
    gauges.write("transmitted", gt, "1");
    gauges.set_attribute("sign", std::string("gauge sense: tension positive"));

    data::GroupWriter faces = sim.subgroup("faces");
    std::vector<double> ft;
    for (std::size_t k = 0; k < r.face_waves.incident.size(); ++k) {
      ft.push_back(r.face_waves.start_s + static_cast<double>(k) * r.face_waves.dt_s);
    }
    faces.write("time", ft, "s");
    faces.write("incident", r.face_waves.incident, "1");
    std::vector<double> refl = r.face_waves.reflected, trans = r.face_waves.transmitted;
    refl.resize(ft.size(), 0.0);
    trans.resize(ft.size(), 0.0);
    faces.write("reflected", refl, "1");
    faces.write("transmitted", trans, "1");
    faces.set_attribute("sign", std::string("compression positive"));

    data::GroupWriter platens = sim.subgroup("platens");
    platens.write("time", r.platens.time_s, "s");
    platens.write("incident_position", r.platens.incident_position_m, "m");
    platens.write("transmitted_position", r.platens.transmitted_position_m, "m");
    platens.write("incident_force", r.platens.incident_force_N, "N");
    platens.write("transmitted_force", r.platens.transmitted_force_N, "N");
  });
}

std::filesystem::path simulation_xdmf_path(const std::filesystem::path& case_path) {
  std::filesystem::path p = case_path;
  p.replace_extension(".simulation.xdmf");
  return p;
}

void write_simulation_xdmf(const std::filesystem::path& case_path, const Model& model,
                           const SimulationResult& r) {
  data::XdmfSeries series;
  series.name = "simulation";
  series.geometry_path = "/simulation/mesh/nodes";
  series.node_count = model.num_nodes();
  series.topology_path = "/simulation/mesh/triangles";
  series.cell_count = model.num_blocks;
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    const std::string base = "/simulation/frames/" + frame_name(k) + "/";
    series.times_s.push_back(r.frames[k].requested_time_s);
    series.attributes.push_back(
        {{"displacement", base + "displacement", data::XdmfCenter::node, model.num_nodes(), 2},
         {"velocity", base + "velocity", data::XdmfCenter::node, model.num_nodes(), 2},
         {"stress", base + "stress", data::XdmfCenter::cell, model.num_blocks, 3},
         {"broken", base + "broken", data::XdmfCenter::cell, model.num_blocks, 1},
         {"open", base + "open", data::XdmfCenter::cell, model.num_blocks, 1}});
  }
  data::write_xdmf(simulation_xdmf_path(case_path), case_path.filename().string(), series);
}

}  // namespace kolsky::solver
