// Contact in the explicit loop (issue 5, docs/fracture.md "Contact in the loop"): face contact
// of bodies never joined (node-to-edge penalty with Coulomb friction), against analytic answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// Stated bound (docs/fracture.md): two bodies pressed together at ~60 MPa overlap by less
// than 0.1 % of the element size (the penalty predicts about 0.003 %).
constexpr double kMaxOverlapFractionOfH = 1e-3;
// Coulomb sliding distance within 3 % (the normal force is quasi-static, not exact).
constexpr double kSlideTolerance = 0.03;
// Growth of the slip after the predicted stop, as a fraction of the slide.
constexpr double kStoppedFraction = 0.02;
// Energy balance of the run: within 2 % of the initial kinetic energy (issue 5).
constexpr double kEnergyTolerance = 0.02;

// Appends a structured grid of nx x ny squares of side h (two triangles each) with its lower
// left corner at (x0, y0) and its own vertices. Edges on its left / right side are tagged as
// the incident / transmitted end when asked.
void add_grid(Mesh* m, double x0, double y0, int nx, int ny, double h, bool incident_end,
              bool transmitted_end) {
  const int base = static_cast<int>(m->vertices.size());
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) m->vertices.push_back({x0 + i * h, y0 + j * h});
  }
  auto v = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m->triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m->triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  }
  for (int j = 0; j < ny; ++j) {
    if (incident_end)
      m->boundary_edges.push_back({v(0, j + 1), v(0, j), BoundaryTag::incident_end});
    if (transmitted_end) {
      m->boundary_edges.push_back({v(nx, j), v(nx, j + 1), BoundaryTag::transmitted_end});
    }
  }
}

// Mass-weighted mean of a nodal field over the blocks whose centroid satisfies `in`.
template <typename In>
double body_mean(const Model& model, const std::vector<double>& field, In in) {
  double sum = 0.0, mass = 0.0;
  for (int b = 0; b < model.num_blocks; ++b) {
    const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
    if (!in(xc)) continue;
    for (int i = 0; i < 3; ++i) sum += model.node_mass[b] * field[3 * b + i];
    mass += 3.0 * model.node_mass[b];
  }
  return sum / mass;
}

TEST(ContactLoop, TwoBlocksPressedTogetherDoNotInterpenetrate) {
  const double h = 1e-3, thickness = 0.01;
  Mesh mesh;
  // Lower body x in [-20, 0] mm, upper body x in [0, 20] mm, offset by h / 3 across so that
  // nodes fall inside the other body's edges.
  add_grid(&mesh, -20 * h, -5 * h, 20, 10, h, true, false);
  add_grid(&mesh, 0.0, -4 * h - h / 3.0, 20, 8, h, false, true);
  mesh.x_min = -20 * h;
  mesh.x_max = 20 * h;
  const data::Material mat = testing::granite();
  const Model model = build_model(mesh, mat, testing::mesh_settings(h), thickness);

  const double v_platen = 5.0;  // m/s; rho c v = 61 MPa
  SimulationOptions opt;
  opt.end_time_s = 20e-6;
  opt.incident.mode = PlatenMode::prescribed_velocity;
  opt.incident.velocity_m_s = [&](double t) { return t < 15e-6 ? v_platen : 0.0; };
  opt.transmitted.mode = PlatenMode::prescribed_velocity;
  opt.transmitted.velocity_m_s = [](double) { return 0.0; };
  opt.contact.without_fracture = true;
  opt.contact.faces = true;
  for (int k = 0; k <= 40; ++k) opt.output_times_s.push_back(opt.end_time_s * k / 40);
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;

  // Interface nodes of each body (reference x = 0).
  std::vector<int> lower, upper;
  for (int b = 0; b < model.num_blocks; ++b) {
    const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
    for (int i = 0; i < 3; ++i) {
      const int n = 3 * b + i;
      if (std::abs(model.x0[n]) < 1e-12) (xc < 0.0 ? lower : upper).push_back(n);
    }
  }
  ASSERT_FALSE(lower.empty());
  ASSERT_FALSE(upper.empty());
  double worst = 0.0, peak_force = 0.0;
  for (const Frame& f : r.frames) {
    peak_force = std::max(peak_force, f.transmitted_force_N);
    // Overlap: how far an upper interface node lies left of the lower body's face at its
    // height (the face interpolated between the lower interface nodes), and vice versa.
    auto face_x = [&](const std::vector<int>& nodes, double y) {
      double best_lo = -1e9, best_hi = 1e9, x_lo = 0.0, x_hi = 0.0;
      for (const int n : nodes) {
        const double yn = model.y0[n] + f.uy[n], xn = model.x0[n] + f.ux[n];
        if (yn <= y && yn > best_lo) best_lo = yn, x_lo = xn;
        if (yn >= y && yn < best_hi) best_hi = yn, x_hi = xn;
      }
      if (best_lo < -1e8 || best_hi > 1e8) return std::nan("");
      if (best_hi - best_lo < 1e-15) return x_lo;
      return x_lo + (x_hi - x_lo) * (y - best_lo) / (best_hi - best_lo);
    };
    for (const int n : upper) {
      const double xf = face_x(lower, model.y0[n] + f.uy[n]);
      if (std::isfinite(xf)) worst = std::max(worst, xf - (model.x0[n] + f.ux[n]));
    }
    for (const int n : lower) {
      const double xf = face_x(upper, model.y0[n] + f.uy[n]);
      if (std::isfinite(xf)) worst = std::max(worst, (model.x0[n] + f.ux[n]) - xf);
    }
  }
  // The force crossed the interface: the wave rho c v over the upper body's section.
  const double c = std::sqrt(mat.youngs_modulus_Pa / mat.density_kg_m3);
  const double expected_force = mat.density_kg_m3 * c * v_platen * thickness * 8 * h;
  std::printf("largest overlap %.3g m = %.3g h, peak transmitted force %.4g N (rho c v A %.4g N)\n",
              worst, worst / h, peak_force, expected_force);
  EXPECT_GT(peak_force, 0.8 * expected_force);
  EXPECT_LT(worst, kMaxOverlapFractionOfH * h);
}

TEST(ContactLoop, SlidingBlockStopsWhereCoulombSays) {
  const double h = 1e-3, thickness = 0.01;
  Mesh mesh;
  // A base (x in [-10, 0] mm, y in [-20, 20] mm) resting on the fixed incident platen, and a
  // block (x in [0, 5] mm, y in [-5, 5] mm) on it; a body acceleration -g(t) along x presses
  // the block onto the base. The block starts sliding along y at v0.
  add_grid(&mesh, -10 * h, -20 * h, 10, 40, h, true, false);
  add_grid(&mesh, 0.0, -5 * h - h / 3.0, 5, 10, h, false, false);
  mesh.x_min = -10 * h;
  mesh.x_max = 5 * h;
  data::Material mat = testing::granite();
  const Model model = build_model(mesh, mat, testing::mesh_settings(h), thickness);
  auto in_block = [](double xc) { return xc > 0.0; };
  auto in_base = [](double xc) { return xc < 0.0; };

  const double mu = 0.5, g0 = 1e5, t_ramp = 30e-6, v0 = 1.2;
  auto g = [&](double t) { return g0 * std::min(1.0, t / t_ramp); };
  SimulationOptions opt;
  opt.incident.mode = PlatenMode::prescribed_velocity;
  opt.incident.velocity_m_s = [](double) { return 0.0; };
  opt.transmitted.mode = PlatenMode::none;
  opt.contact.without_fracture = true;
  opt.contact.faces = true;
  opt.contact.friction_coefficient = mu;
  opt.body_acceleration_x_m_s2 = [&](double t) { return -g(t); };
  opt.initial_vx.assign(model.num_nodes(), 0.0);
  opt.initial_vy.assign(model.num_nodes(), 0.0);
  for (int b = 0; b < model.num_blocks; ++b) {
    const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
    if (xc > 0.0) {
      for (int i = 0; i < 3; ++i) opt.initial_vy[3 * b + i] = v0;
    }
  }

  // Coulomb: the friction mu m_block g(t) decelerates the block and accelerates the base, so
  // the relative speed falls as v0 - mu (1 + m_block / m_base) G(t), G = integral of g.
  const double ratio = (5.0 * 10.0) / (10.0 * 40.0);
  const double a = mu * (1.0 + ratio);
  const double v_after_ramp = v0 - a * g0 * t_ramp / 2.0;
  ASSERT_GT(v_after_ramp, 0.0);
  const double t_stop = t_ramp + v_after_ramp / (a * g0);
  const double slide =
      v0 * t_ramp - a * g0 * t_ramp * t_ramp / 6.0 + v_after_ramp * v_after_ramp / (2.0 * a * g0);
  opt.end_time_s = t_stop + 6e-6;
  const double t_check = t_stop + 2e-6;  // after the stop: the slip must not grow any more
  opt.output_times_s = {0.0, t_check, opt.end_time_s};
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  const Frame& f = r.frames.back();
  const double rel_u = body_mean(model, f.uy, in_block) - body_mean(model, f.uy, in_base);
  const Frame& fc = r.frames[1];
  const double rel_u_check = body_mean(model, fc.uy, in_block) - body_mean(model, fc.uy, in_base);
  std::printf("slid %.5g m (Coulomb %.5g m), %.5g m at t_stop + 2 us\n", rel_u, slide, rel_u_check);
  EXPECT_NEAR(rel_u, slide, kSlideTolerance * slide);
  // Stopped: the block only rocks on the stick springs after t_stop (its mean velocity
  // oscillates by a few % of v0), the slip does not grow.
  EXPECT_NEAR(rel_u_check, rel_u, kStoppedFraction * slide);
  // Energy: kinetic + elastic + friction = initial kinetic + work of the body force.
  const Energy& e0 = r.frames.front().energy;
  const Energy& e1 = f.energy;
  EXPECT_GT(e1.friction_J, 0.0);
  std::printf("initial kinetic %.5g J, friction %.5g J, body work %.5g J, balance %.3g J\n",
              e0.kinetic_J, e1.friction_J, e1.work_body_J, e1.balance_J() - e0.balance_J());
  EXPECT_NEAR(e1.balance_J(), e0.balance_J(), kEnergyTolerance * e0.kinetic_J);
}

// A copy of a block's own opposite vertex is not a face contact (issue 5: the Specimen III
// blow-up). A free strip, one row of triangles 0.3 h high (less than the search margin of 0.5
// mean surface edges), the top vertices shifted by h / 2 so that each apex lies above the
// middle of the opposite free edge: the node copies of the neighbouring blocks at each apex
// are candidates of that edge, and sit on the triangle's boundary. Nothing loads the body: it must
// stay at rest. The old filter (only the edge's own vertices excluded) pushed those copies out
// through the bottom edge from a depth of 0.3 h at the first step.
TEST(ContactLoop, CopiesOfABlocksOwnVerticesAreNotFaceContacts) {
  const double h = 1e-3, thickness = 0.01, squash = 0.3;
  const int nx = 10, ny = 1;  // one row: every node is on a surface edge (a contact candidate)
  Mesh mesh;
  for (int j = 0; j <= ny; ++j) {
    const double y = j == 0 ? 0.0 : squash * h + (j - 1) * h;
    const double shift = j == 0 ? 0.0 : -0.5 * h;  // apexes above the middle of the bottom edges
    for (int i = 0; i <= nx; ++i) mesh.vertices.push_back({i * h + shift, y});
  }
  auto v = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      mesh.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      mesh.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  }
  mesh.x_min = -0.5 * h;
  mesh.x_max = nx * h;
  const Model model = build_model(mesh, testing::granite(), testing::mesh_settings(h), thickness);
  SimulationOptions opt;
  opt.end_time_s = 2e-6;
  opt.incident.mode = PlatenMode::none;
  opt.transmitted.mode = PlatenMode::none;
  opt.contact.without_fracture = true;
  opt.contact.faces = true;
  opt.output_times_s = {0.0, 1e-6, opt.end_time_s};
  const SimulationResult r = simulate(model, {}, {}, opt);
  ASSERT_TRUE(r.ok()) << r.message;
  double speed = 0.0, energy = 0.0;
  for (const Frame& f : r.frames) {
    for (int n = 0; n < model.num_nodes(); ++n) {
      speed = std::max(speed, std::hypot(f.vx[n], f.vy[n]));
    }
    energy = std::max(energy, f.energy.kinetic_J + f.energy.contact_J);
  }
  std::printf("body at rest with face contact: largest nodal speed %.3g m/s, energy %.3g J\n",
              speed, energy);
  EXPECT_EQ(speed, 0.0);
  EXPECT_EQ(energy, 0.0);
}

}  // namespace
}  // namespace kolsky::solver
