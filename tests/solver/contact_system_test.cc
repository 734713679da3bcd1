// Broad phase of face contact (solver/src/contact_system.h, docs/fracture.md "Broad phase"):
// the incremental candidate list (full builds on movement, new surface admitted the step it
// appears) finds every touching (node, edge) pair that an all-pairs search finds, for contacts
// shallower than an element (what the penalty allows: ContactLoop.TwoBlocksPressedTogether...).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../../solver/src/contact_system.h"
#include "kolsky/solver/model.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// The two lists act through the same narrow phase, so their forces differ only by the order
// of the sums.
constexpr double kForceAgreement = 1e-12;  // relative to the largest nodal force

// An n x n grid of squares of side h (two triangles each), one mesh.
Mesh square_grid(int n, double h) {
  Mesh m;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.vertices.push_back({i * h, j * h});
  }
  auto v = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  }
  m.x_min = 0.0;
  m.x_max = n * h;
  return m;
}

TEST(ContactBroadPhase, IncrementalListFindsEveryTouchOfAnAllPairsSearch) {
  const int n = 12;
  const double h = 1e-3, side = n * h, thickness = 0.01;
  const Model model =
      build_model(square_grid(n, h), testing::granite(), testing::mesh_settings(h), thickness);
  const int nn = model.num_nodes(), nb = model.num_blocks;

  // A shear crack: the edges on the line y = side / 2 become surface one by one (every 16
  // steps) while the upper half slides along it by up to 2.5 h, sinks into the lower half by up
  // to 0.05 h and turns by 2 mrad; the whole body drifts by 3 mm, which forces full builds.
  // After a slide of one element its nodes press on edges that were never their neighbours'.
  // Random interior edges become surface too (admissions that touch nothing).
  std::vector<int> upper(nb);
  for (int b = 0; b < nb; ++b) {
    const double yc = (model.y0[3 * b] + model.y0[3 * b + 1] + model.y0[3 * b + 2]) / 3.0;
    upper[b] = yc > 0.5 * side ? 1 : 0;
  }
  std::vector<int> cut, interior;
  for (int e = 0; e < model.num_edges; ++e) {
    (upper[model.edge_block_a[e]] != upper[model.edge_block_b[e]] ? cut : interior).push_back(e);
  }
  std::mt19937 rng(7);
  std::shuffle(interior.begin(), interior.end(), rng);
  interior.resize(24);
  std::vector<std::pair<int, int>> breaks;  // (step, edge)
  for (std::size_t k = 0; k < cut.size(); ++k) breaks.push_back({16 * static_cast<int>(k), cut[k]});
  for (std::size_t k = 0; k < interior.size(); ++k) {
    breaks.push_back({5 + 13 * static_cast<int>(k), interior[k]});
  }
  std::sort(breaks.begin(), breaks.end());

  detail::ContactSettings local;
  local.faces = true;
  local.broken_pairs = false;
  local.friction_coefficient = 0.5;
  detail::ContactSettings all_pairs = local;
  all_pairs.margin_fraction = 1e3;  // every pair a candidate, never a rebuild
  detail::ContactSystem incremental(model, local), reference(model, all_pairs);

  const int steps = 400;
  const double dt = 1e-8;
  std::vector<double> ux(nn, 0.0), uy(nn, 0.0), vx(nn, 0.0), vy(nn, 0.0);
  std::vector<float> weight(model.num_springs(), 1.0f);
  std::vector<double> f1x(nn, 0.0), f1y(nn, 0.0), f2x(nn, 0.0), f2y(nn, 0.0);
  std::vector<int> touched1, touched2;
  std::uniform_real_distribution<double> jitter(-2e-6, 2e-6);
  std::vector<double> jx(nn), jy(nn);
  for (int i = 0; i < nn; ++i) {
    jx[i] = jitter(rng);
    jy[i] = jitter(rng);
  }
  int touching_steps = 0, most_active = 0;
  std::size_t next = 0;
  for (int step = 0; step < steps; ++step) {
    const double s = static_cast<double>(step) / steps;
    double node_step = 0.0;  // the largest displacement of this step (the loop's bound)
    for (int i = 0; i < nn; ++i) {
      double new_x = 0.0, new_y = 3e-3 * s;
      if (upper[i / 3]) {
        const double angle = 2e-3 * s;
        const double rx = model.x0[i] - 0.5 * side, ry = model.y0[i] - 0.5 * side;
        new_x += 2.5 * h * s + (std::cos(angle) - 1.0) * rx - std::sin(angle) * ry;
        new_y += -0.05 * h * s + std::sin(angle) * rx + (std::cos(angle) - 1.0) * ry;
      }
      const double nux = new_x + s * jx[i], nuy = new_y + s * jy[i];
      vx[i] = (nux - ux[i]) / dt;
      vy[i] = (nuy - uy[i]) / dt;
      node_step = std::max(node_step, std::hypot(nux - ux[i], nuy - uy[i]));
      ux[i] = nux;
      uy[i] = nuy;
    }
    for (; next < breaks.size() && breaks[next].first == step; ++next) {
      incremental.add_surface_edge(breaks[next].second);
      reference.add_surface_edge(breaks[next].second);
    }
    std::fill(f1x.begin(), f1x.end(), 0.0);
    std::fill(f1y.begin(), f1y.end(), 0.0);
    std::fill(f2x.begin(), f2x.end(), 0.0);
    std::fill(f2y.begin(), f2y.end(), 0.0);
    incremental.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step,
                       node_step, f1x.data(), f1y.data(), &touched1);
    reference.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step, node_step,
                     f2x.data(), f2y.data(), &touched2);
    ASSERT_EQ(incremental.active_pairs(), reference.active_pairs()) << "step " << step;
    double largest = 0.0, worst = 0.0;
    for (int i = 0; i < nn; ++i) {
      largest = std::max({largest, std::abs(f2x[i]), std::abs(f2y[i])});
      worst = std::max({worst, std::abs(f1x[i] - f2x[i]), std::abs(f1y[i] - f2y[i])});
    }
    ASSERT_LE(worst, kForceAgreement * largest) << "step " << step;
    if (reference.active_pairs() > 0) ++touching_steps;
    most_active = std::max(most_active, reference.active_pairs());
  }
  const std::size_t listed = incremental.candidate_pairs().size();
  const std::size_t all = reference.candidate_pairs().size();
  std::printf(
      "broad phase: %d of %d steps with face contacts (at most %d); incremental list %d full "
      "builds, %zu candidates at the end; all-pairs list %d build, %zu candidates\n",
      touching_steps, steps, most_active, incremental.builds(), listed, reference.builds(), all);
  // The scene must exercise what it checks: contacts, and several builds between admissions.
  EXPECT_GT(touching_steps, steps / 4);
  EXPECT_GE(incremental.builds(), 3);
  EXPECT_EQ(reference.builds(), 1);
  // And the list stays local: a small part of all pairs.
  EXPECT_LT(10 * listed, all);
}

}  // namespace
}  // namespace kolsky::solver
