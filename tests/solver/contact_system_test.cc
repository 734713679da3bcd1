// Broad phase of face contact (solver/src/contact_system.h, docs/fracture.md "Broad phase"):
// the incremental candidate list (full builds on movement, new surface admitted the step it
// appears) finds every touching (node, edge) pair that an all-pairs search finds, for contacts
// shallower than an element (what the penalty allows: ContactLoop.TwoBlocksPressedTogether...).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "kolsky/solver/model.h"
#include "solver_detail.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

// The two lists act through the same narrow phase, so their forces differ only by the order
// of the sums.
constexpr double kForceAgreement = 1e-12;  // relative to the largest nodal force

// Face contact only (no broken pairs), friction 0.5: the settings of every test here.
detail::ContactSettings faces_only() {
  detail::ContactSettings s;
  s.faces = true;
  s.broken_pairs = false;
  s.friction_coefficient = 0.5;
  return s;
}

// The blocks above y = side / 2 (upper[b] = 1) and the edges: those across that line (`cut`)
// and the rest (`interior`).
struct HalfSplit {
  std::vector<int> upper, cut, interior;
};
HalfSplit split_at_half_height(const Model& model, double side) {
  HalfSplit h;
  h.upper.resize(model.num_blocks);
  for (int b = 0; b < model.num_blocks; ++b) {
    const double yc = (model.y0[3 * b] + model.y0[3 * b + 1] + model.y0[3 * b + 2]) / 3.0;
    h.upper[b] = yc > 0.5 * side ? 1 : 0;
  }
  for (int e = 0; e < model.num_edges; ++e) {
    const bool across = h.upper[model.edge_block_a[e]] != h.upper[model.edge_block_b[e]];
    (across ? h.cut : h.interior).push_back(e);
  }
  return h;
}

// One step of both lists at (ux, uy): the incremental one given the step's bound `node_step`,
// the reference none (no drift check skipped, no candidate asleep). They must hold the same
// pairs in contact and give the same forces.
void compare_lists(detail::ContactSystem* incremental, detail::ContactSystem* reference,
                   const std::vector<float>& weight, const std::vector<double>& ux,
                   const std::vector<double>& uy, const std::vector<double>& vx,
                   const std::vector<double>& vy, double dt, int step, double node_step) {
  const std::size_t nn = ux.size();
  std::vector<double> f1x(nn, 0.0), f1y(nn, 0.0), f2x(nn, 0.0), f2y(nn, 0.0);
  std::vector<int> touched1, touched2;
  incremental->forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step,
                      node_step, f1x.data(), f1y.data(), &touched1);
  reference->forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step,
                    std::numeric_limits<double>::infinity(), f2x.data(), f2y.data(), &touched2);
  ASSERT_EQ(incremental->active_pairs(), reference->active_pairs()) << "step " << step;
  double largest = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < nn; ++i) {
    largest = std::max({largest, std::abs(f2x[i]), std::abs(f2y[i])});
    worst = std::max({worst, std::abs(f1x[i] - f2x[i]), std::abs(f1y[i] - f2y[i])});
  }
  ASSERT_LE(worst, kForceAgreement * largest) << "step " << step;
}

TEST(ContactBroadPhase, IncrementalListFindsEveryTouchOfAnAllPairsSearch) {
  const int n = 12;
  const double h = 1e-3, side = n * h, thickness = 0.01;
  const Model model = build_model(testing::square_grid(n, n, h), testing::granite(),
                                  testing::mesh_settings(h), thickness);
  const int nn = model.num_nodes();

  // A shear crack: the edges on the line y = side / 2 become surface one by one (every 16
  // steps) while the upper half slides along it by up to 2.5 h, sinks into the lower half by up
  // to 0.05 h and turns by 2 mrad; the whole body drifts by 3 mm as well (which the drift check's
  // frame takes out: the slide alone forces the full builds).
  // After a slide of one element its nodes press on edges that were never their neighbours'.
  // Random interior edges become surface too (admissions that touch nothing).
  auto [upper, cut, interior] = split_at_half_height(model, side);
  std::mt19937 rng(7);
  std::shuffle(interior.begin(), interior.end(), rng);
  interior.resize(24);
  std::vector<std::pair<int, int>> breaks;  // (step, edge)
  for (std::size_t k = 0; k < cut.size(); ++k) breaks.push_back({16 * static_cast<int>(k), cut[k]});
  for (std::size_t k = 0; k < interior.size(); ++k) {
    breaks.push_back({5 + 13 * static_cast<int>(k), interior[k]});
  }
  std::sort(breaks.begin(), breaks.end());

  detail::ContactSettings local = faces_only();
  detail::ContactSettings all_pairs = local;
  all_pairs.margin_fraction = 1e3;  // every pair a candidate, never a rebuild
  detail::ContactSystem incremental(model, local), reference(model, all_pairs);

  const int steps = 400;
  const double dt = 1e-8;
  std::vector<double> ux(nn, 0.0), uy(nn, 0.0), vx(nn, 0.0), vy(nn, 0.0);
  std::vector<float> weight(model.num_springs(), 1.0f);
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
    ASSERT_NO_FATAL_FAILURE(
        compare_lists(&incremental, &reference, weight, ux, uy, vx, vy, dt, step, node_step));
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

// A carried crack: a 12 x 12 grid whose upper half, slid by 1.2 h (its nodes over blocks that
// are not their vertices'), presses 0.05 h into the lower and slides on by 0.3 h (the frame's
// drift 0.15 h, under m / 2), plus `jump` h at once at step `jump_step`, while the whole body
// turns by 1 mrad and travels 10 mm (25 margins) in 400 steps. Cut edge k becomes surface at
// step admit_at(k). Every step the incremental list must hold the all-pairs list's contacts and
// forces.
struct CarriedCrack {
  int touching_steps = 0, builds = 0;
};
template <typename AdmitAt>
CarriedCrack carry_a_crack(double jump, int jump_step, AdmitAt admit_at) {
  const int n = 12;
  const double h = 1e-3, side = n * h, thickness = 0.01;
  const Model model = build_model(testing::square_grid(n, n, h), testing::granite(),
                                  testing::mesh_settings(h), thickness);
  const int nn = model.num_nodes();
  const HalfSplit half = split_at_half_height(model, side);
  detail::ContactSettings local = faces_only();
  detail::ContactSettings all_pairs = local;
  all_pairs.margin_fraction = 1e3;
  detail::ContactSystem incremental(model, local), reference(model, all_pairs);
  const int steps = 400;
  const double dt = 1e-8, travel = 10e-3, turn = 1e-3;
  std::vector<double> ux(nn, 0.0), uy(nn, 0.0), vx(nn, 0.0), vy(nn, 0.0);
  const std::vector<float> weight(model.num_springs(), 1.0f);
  CarriedCrack out;
  for (int step = 0; step < steps; ++step) {
    const double s = static_cast<double>(step) / steps;
    const double c = std::cos(turn * s), sn = std::sin(turn * s);
    const double slide = 1.2 + 0.3 * s + (step >= jump_step ? jump : 0.0);
    double node_step = 0.0;
    for (int i = 0; i < nn; ++i) {
      double x = model.x0[i], y = model.y0[i];
      if (half.upper[i / 3]) {
        x += slide * h;
        y -= 0.05 * h * s;
      }
      // The whole body: turned about its centre, then carried along x.
      const double rx = x - 0.5 * side, ry = y - 0.5 * side;
      const double nux = 0.5 * side + c * rx - sn * ry + travel * s - model.x0[i];
      const double nuy = 0.5 * side + sn * rx + c * ry - model.y0[i];
      vx[i] = (nux - ux[i]) / dt;
      vy[i] = (nuy - uy[i]) / dt;
      node_step = std::max(node_step, std::hypot(nux - ux[i], nuy - uy[i]));
      ux[i] = nux;
      uy[i] = nuy;
    }
    for (std::size_t k = 0; k < half.cut.size(); ++k) {
      if (admit_at(static_cast<int>(k)) != step) continue;
      incremental.add_surface_edge(half.cut[k]);
      reference.add_surface_edge(half.cut[k]);
    }
    compare_lists(&incremental, &reference, weight, ux, uy, vx, vy, dt, step, node_step);
    if (::testing::Test::HasFatalFailure()) return out;
    if (reference.active_pairs() > 0) ++out.touching_steps;
  }
  out.builds = incremental.builds();
  std::printf("carried crack: %d of %d steps with face contacts, %d full builds\n",
              out.touching_steps, steps, out.builds);
  return out;
}

// The drift check measures in a frame that moves with the nodes' middle displacement, so a
// translation of the whole body (the specimen travels with the bars) costs no full build: with
// the cut surface from the start, one build.
TEST(ContactBroadPhase, ATranslationOfTheWholeBodyCostsNoBuild) {
  const CarriedCrack c = carry_a_crack(0.0, 400, [](int) { return 0; });
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_GT(c.touching_steps, 200);
  EXPECT_EQ(c.builds, 1);
}

// Admissions query in the frame. The even cut edges are surface from the start; the odd ones
// join later, so that their nodes press on old edges and old nodes on theirs. Three join at steps
// 160-164, 4 mm of travel after the only build: a query at the node's own position would look
// 4 mm off, past its reach of about 2 mm. At step 250 the upper half jumps 0.5 h, which forces a
// build with the frame 6 mm out, and the other three join in the 3 steps after it: a frame kept
// across the build would put those queries 6 mm off until the next drift check.
TEST(ContactBroadPhase, AdmissionsAfterTheBodyHasTravelledFindTheirPairs) {
  const CarriedCrack c = carry_a_crack(0.5, 250, [](int k) {
    if (k % 2 == 0) return 0;
    return k < 6 ? 160 + k - 1 : 251 + (k - 7) / 2;
  });
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_GT(c.touching_steps, 300);
  EXPECT_EQ(c.builds, 2);
}

// Full builds and admissions search their pairs in parallel (above 64 box queries); the list
// and the forces must not depend on the thread count. A 40 x 40 grid whose 40 edges across the
// middle become surface at once (80 block edges and their new nodes: over 64 queries), then 40
// random interior edges at once; the upper half slides and the body drifts (full builds with
// over 64 surface edges).
TEST(ContactBroadPhase, OneAndTwoThreadsListTheSamePairsAndForces) {
  const int n = 40;
  const double h = 1e-3, side = n * h, thickness = 0.01;
  const Model model = build_model(testing::square_grid(n, n, h), testing::granite(),
                                  testing::mesh_settings(h), thickness);
  const int nn = model.num_nodes();
  auto [upper, cut, interior] = split_at_half_height(model, side);
  ASSERT_GT(2 * cut.size(), 64u);
  std::mt19937 rng(11);
  std::shuffle(interior.begin(), interior.end(), rng);
  interior.resize(40);
  detail::ContactSettings one = faces_only();
  detail::ContactSettings two = one;
  two.num_threads = 2;
  detail::ContactSystem serial(model, one), parallel(model, two);
  const int steps = 200;
  const double dt = 1e-8;
  std::vector<double> ux(nn, 0.0), uy(nn, 0.0), vx(nn, 0.0), vy(nn, 0.0);
  std::vector<float> weight(model.num_springs(), 1.0f);
  std::vector<double> f1x(nn), f1y(nn), f2x(nn), f2y(nn);
  std::vector<int> touched1, touched2;
  int touching_steps = 0;
  for (int step = 0; step < steps; ++step) {
    const double s = static_cast<double>(step) / steps;
    double node_step = 0.0;
    for (int i = 0; i < nn; ++i) {
      const double nux = upper[i / 3] ? 2.0 * h * s : 0.0;
      const double nuy = 3e-3 * s - (upper[i / 3] ? 0.05 * h * s : 0.0);
      vx[i] = (nux - ux[i]) / dt;
      vy[i] = (nuy - uy[i]) / dt;
      node_step = std::max(node_step, std::hypot(nux - ux[i], nuy - uy[i]));
      ux[i] = nux;
      uy[i] = nuy;
    }
    for (detail::ContactSystem* cs : {&serial, &parallel}) {
      if (step == 1) {  // after the first build: an admission
        for (const int e : cut) cs->add_surface_edge(e);
      }
      if (step == 60) {
        for (const int e : interior) cs->add_surface_edge(e);
      }
    }
    std::fill(f1x.begin(), f1x.end(), 0.0);
    std::fill(f1y.begin(), f1y.end(), 0.0);
    std::fill(f2x.begin(), f2x.end(), 0.0);
    std::fill(f2y.begin(), f2y.end(), 0.0);
    const double w1 = serial.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt,
                                    step, node_step, f1x.data(), f1y.data(), &touched1);
    const double w2 = parallel.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt,
                                      step, node_step, f2x.data(), f2y.data(), &touched2);
    ASSERT_EQ(serial.candidate_pairs(), parallel.candidate_pairs()) << "step " << step;
    ASSERT_EQ(f1x, f2x) << "step " << step;
    ASSERT_EQ(f1y, f2y) << "step " << step;
    ASSERT_EQ(w1, w2) << "step " << step;
    if (serial.active_pairs() > 0) ++touching_steps;
  }
  EXPECT_GT(touching_steps, steps / 4);
  EXPECT_GE(serial.builds(), 3);
}

// The worst case of the admission bound: a block edge becomes surface while both its ends are
// surface already (the block's other edges are outline), 1.66 m from an outline node of another
// block; then both bodies move back along the edge's normal by up to 0.96 m each, through their
// references (every node stays within m / 2 of its reference: no full build), closing the
// pair by 1.92 m. With new edges admitted at 3 m / 2 (an earlier version) the contact was missed
// for 14 steps; at 2 m it is found when the all-pairs list finds it.
TEST(ContactBroadPhase, ANewEdgeWithOldEndsAndAReversingNodeIsFoundInTime) {
  const double h = 1e-3, m = 0.5 * h;  // margin: half the mean outline edge (h)
  const Model model = build_model(testing::square_grid(3, 3, h), testing::granite(),
                                  testing::mesh_settings(h), 0.01);
  const int nn = model.num_nodes(), nb = model.num_blocks;
  auto block_near = [&](double x, double y) {
    int best = -1;
    double best_d = 1e9;
    for (int b = 0; b < nb; ++b) {
      const double xc = (model.x0[3 * b] + model.x0[3 * b + 1] + model.x0[3 * b + 2]) / 3.0;
      const double yc = (model.y0[3 * b] + model.y0[3 * b + 1] + model.y0[3 * b + 2]) / 3.0;
      if (std::hypot(xc - x, yc - y) < best_d) {
        best_d = std::hypot(xc - x, yc - y);
        best = b;
      }
    }
    return best;
  };
  // T: the lower triangle of the bottom-right square (two outline edges); its diagonal breaks.
  // S: the lower triangle of the bottom-left square, the body whose node approaches it.
  const int T = block_near(8.0 / 3.0 * h, 1.0 / 3.0 * h), S = block_near(2.0 / 3.0 * h, h / 3.0);
  int diagonal = -1;
  for (int e = 0; e < model.num_edges; ++e) {
    const bool a_side = model.edge_block_a[e] == T, b_side = model.edge_block_b[e] == T;
    if (!a_side && !b_side) continue;
    const int j = a_side ? model.edge_local_a[e] : model.edge_local_b[e];
    const int n0 = 3 * T + j, n1 = 3 * T + (j + 1) % 3;
    const double mx = 0.5 * (model.x0[n0] + model.x0[n1]), my = 0.5 * (model.y0[n0] + model.y0[n1]);
    if (std::hypot(mx - 2.5 * h, my - 0.5 * h) < 1e-9) diagonal = e;
  }
  ASSERT_GE(diagonal, 0);
  detail::ContactSettings local = faces_only();
  local.margin_fraction = 0.5;  // the layout below is in units of m = 0.5 h (not the default)
  detail::ContactSettings all_pairs = local;
  all_pairs.margin_fraction = 1e3;
  detail::ContactSystem incremental(model, local), reference(model, all_pairs);
  // S is placed so that its node at (h, 0) sits 0.7 m off the diagonal's midpoint along the
  // diagonal's normal n (1.66 m when the diagonal becomes surface at step 50, after S and T
  // moved apart by 0.48 m each); the rest of the mesh is moved out of the way.
  const double nx = -1.0 / std::sqrt(2.0), ny = 1.0 / std::sqrt(2.0);
  const double start = 0.7 * m, amplitude = 0.48 * m, dt = 1e-8;
  std::vector<double> base_x(nn, 0.0), base_y(nn, 0.0);
  for (int k = 0; k < nn; ++k) {
    const int b = k / 3;
    if (b == S) {
      base_x[k] = 1.5 * h + start * nx;
      base_y[k] = 0.5 * h + start * ny;
    } else if (b != T) {
      base_y[k] = 20.0 * h;
    }
  }
  std::vector<double> ux = base_x, uy = base_y, vx(nn, 0.0), vy(nn, 0.0);
  std::vector<double> f1x(nn), f1y(nn), f2x(nn), f2y(nn);
  std::vector<float> weight(model.num_springs(), 1.0f);
  std::vector<int> touched1, touched2;
  int contact_steps = 0;
  for (int step = 0; step <= 150; ++step) {
    // S moves away along n and T the other way by `amplitude` each, then both come back and
    // go as far the other way: their gap first opens by 2 a, then closes by 4 a.
    const double s = step <= 50 ? amplitude * step / 50.0 : amplitude * (1.0 - (step - 50) / 50.0);
    double node_step = 0.0;
    for (int k = 0; k < nn; ++k) {
      const int b = k / 3;
      const double sign = b == S ? 1.0 : (b == T ? -1.0 : 0.0);
      const double nux = base_x[k] + sign * s * nx, nuy = base_y[k] + sign * s * ny;
      vx[k] = (nux - ux[k]) / dt;
      vy[k] = (nuy - uy[k]) / dt;
      node_step = std::max(node_step, std::hypot(nux - ux[k], nuy - uy[k]));
      ux[k] = nux;
      uy[k] = nuy;
    }
    if (step == 50) {
      incremental.add_surface_edge(diagonal);
      reference.add_surface_edge(diagonal);
    }
    std::fill(f1x.begin(), f1x.end(), 0.0);
    std::fill(f1y.begin(), f1y.end(), 0.0);
    std::fill(f2x.begin(), f2x.end(), 0.0);
    std::fill(f2y.begin(), f2y.end(), 0.0);
    const double bound = step == 0 ? std::numeric_limits<double>::infinity() : node_step;
    incremental.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step, bound,
                       f1x.data(), f1y.data(), &touched1);
    reference.forces(weight.data(), ux.data(), uy.data(), vx.data(), vy.data(), dt, step,
                     std::numeric_limits<double>::infinity(), f2x.data(), f2y.data(), &touched2);
    ASSERT_EQ(incremental.active_pairs(), reference.active_pairs()) << "step " << step;
    if (reference.active_pairs() > 0) ++contact_steps;
  }
  std::printf("new edge with old ends: %d steps in contact, %d full builds\n", contact_steps,
              incremental.builds());
  EXPECT_GT(contact_steps, 0);         // the pair does touch
  EXPECT_EQ(incremental.builds(), 1);  // and no full build rescued the list
}

}  // namespace
}  // namespace kolsky::solver
