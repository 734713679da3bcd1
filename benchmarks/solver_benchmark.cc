// CDEM solver throughput (issue 4): block-steps per second for
//   (a) a 0.4 m x 0.05 m strip, 1 mm elements, struck at one end, 3000 steps;
//   (b) the study's Specimen III scene (data/scenarios/study/specimen-III-100MPa.toml), elastic,
//       1 mm elements, 3000 steps;
// at 1 and 2 threads; and (issue 5)
//   (c) the 100 MPa Specimen III scene, 1 mm, the whole 400 us, fracture and contact on
//       (BM_SpecimenIIIFracture, one iteration: wall time, CPU time, block-steps/s; compare its
//       CPU time per block-step with (b)'s); BM_SpecimenIIIFractureShared the same scene with
//       intact interfaces as shared nodes (softening as extrinsic cohesive springs): compare
//       with BM_SpecimenIIIShared.
// The *Shared variants run (a) and (b) with intact interfaces as shared nodes
// (SimulationOptions::intact_interfaces, docs/solver.md "Shared nodes") at their own stable step.
// Counters: blocks, bytes per block (model + integrator state), the stable
// step as a multiple of h / c (h the maximum element size, c = sqrt(E / rho)).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <optional>

#include "kolsky/data/scenario.h"
#include "kolsky/solver/case_output.h"
#include "kolsky/solver/mesh.h"
#include "kolsky/solver/model.h"
#include "kolsky/solver/simulate.h"

namespace {

using namespace kolsky;

template <typename T>
double bytes(const std::vector<T>& v) {
  return static_cast<double>(v.size() * sizeof(T));
}

double model_bytes(const solver::Model& m) {
  return bytes(m.x0) + bytes(m.y0) + bytes(m.vertex) + bytes(m.grad_x) + bytes(m.grad_y) +
         bytes(m.volume) + bytes(m.node_mass) + bytes(m.min_altitude) + bytes(m.neighbour_block) +
         bytes(m.neighbour_edge) + bytes(m.edge_id) + bytes(m.start_spring) + bytes(m.spring_sxx) +
         bytes(m.spring_syy) + bytes(m.spring_sxy) + bytes(m.edge_block_a) + bytes(m.edge_block_b) +
         bytes(m.edge_local_a) + bytes(m.edge_local_b) + bytes(m.edge_length) + bytes(m.edge_nx) +
         bytes(m.edge_ny) + bytes(m.spring_kn) + bytes(m.spring_ks) + bytes(m.partner_start) +
         bytes(m.partner_end) + bytes(m.kernel_grad_x) + bytes(m.kernel_grad_y) +
         bytes(m.kernel_sxx) + bytes(m.kernel_syy) + bytes(m.kernel_sxy) +
         bytes(m.incident_contact_nodes) + bytes(m.transmitted_contact_nodes) +
         bytes(m.incident_contact_k) + bytes(m.transmitted_contact_k);
}

// Integrator state per block: u, u_next, v (x and y), contact force (x) per node, 1/m, spring
// flags (two semi-springs per shared edge, about 1.5 shared edges per block).
double state_bytes_per_block() { return 3.0 * 7.0 * 8.0 + 8.0 + 3.0; }

struct Scene {
  solver::Model model;
  data::BarSetup bars;
  data::IncidentPulse pulse;
  solver::SimulationOptions options;
  data::Material material;
  double h = 1e-3;
};

std::unique_ptr<Scene> strip() {
  auto s = std::make_unique<Scene>();
  data::Specimen spec;
  spec.outline.shape = data::OutlineShape::rectangle;
  spec.outline.length_m = 0.4;
  spec.outline.height_m = 0.05;
  spec.thickness_m = 0.01;
  data::MeshSettings ms;
  ms.max_element_size_m = s->h;
  data::Material mat;
  mat.density_kg_m3 = 3310;
  mat.youngs_modulus_Pa = 44.9e9;
  mat.poisson_ratio = 0.22;
  s->model = solver::build_model(solver::mesh_specimen(spec, ms), mat, ms, spec.thickness_m);
  s->options.incident.mode = solver::PlatenMode::prescribed_velocity;
  s->options.incident.velocity_m_s = [](double) { return 1.0; };
  s->options.transmitted.mode = solver::PlatenMode::none;
  return s;
}

std::unique_ptr<Scene> specimen_iii() {
  auto s = std::make_unique<Scene>();
  const data::Scenario sc = data::load_scenario(std::string(KOLSKY_SOURCE_DIR) +
                                                "/data/scenarios/study/specimen-III-100MPa.toml");
  s->h = sc.mesh.max_element_size_m;
  s->model = solver::build_model(solver::mesh_specimen(sc.specimen, sc.mesh), sc.material, sc.mesh,
                                 sc.specimen.thickness_m);
  s->material = sc.material;
  s->bars = sc.bars;
  s->pulse = sc.loading;
  s->options = solver::scenario_simulation_options(sc);
  s->options.output_times_s.clear();
  return s;
}

void run(benchmark::State& state, Scene& scene,
         data::IntactInterfaces mode = data::IntactInterfaces::springs) {
  constexpr int kSteps = 3000;
  const int threads = static_cast<int>(state.range(0));
  solver::SimulationOptions opt = scene.options;
  opt.num_threads = threads;
  opt.intact_interfaces = mode;
  solver::SimulationOptions undamped = opt;  // the limit without damping, as before
  undamped.mass_damping_1_s = 0.0;
  opt.stable_step = solver::stable_time_step(scene.model, undamped);
  const double dt = 0.9 * opt.stable_step->limit_s;
  opt.end_time_s = kSteps * dt;
  for (auto _ : state) {
    const solver::SimulationResult r = solver::simulate(scene.model, scene.bars, scene.pulse, opt);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.steps);
  }
  const solver::Model& m = scene.model;
  const double c = std::sqrt(m.youngs_modulus_Pa / m.density_kg_m3);
  state.counters["blocks"] = m.num_blocks;
  state.counters["block_steps_per_s"] = benchmark::Counter(
      static_cast<double>(m.num_blocks) * kSteps, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_block"] = model_bytes(m) / m.num_blocks + state_bytes_per_block();
  state.counters["dt_over_h_c"] = dt / (scene.h / c);
  state.counters["limit_over_h_c"] = opt.stable_step->limit_s / (scene.h / c);
}

void BM_Strip(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = strip();
  run(state, *scene);
}
void BM_SpecimenIII(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run(state, *scene);
}
void BM_StripShared(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = strip();
  run(state, *scene, data::IntactInterfaces::shared_nodes);
}
void BM_SpecimenIIIShared(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run(state, *scene, data::IntactInterfaces::shared_nodes);
}

// The whole fracture scene: 400 us with breaking and contact (the 60 s bar), with
// the scenario's softening; intact interfaces as springs (default) or shared nodes (extrinsic
// cohesive springs, solver/src/crack_interfaces.h).
void run_fracture(benchmark::State& state, Scene& scene, data::IntactInterfaces mode,
                  bool face_contact = false, bool corotational = false) {
  const int threads = static_cast<int>(state.range(0));
  solver::SimulationOptions opt = scene.options;
  opt.num_threads = threads;
  opt.intact_interfaces = mode;
  opt.contact.faces = face_contact;
  opt.corotational_blocks = corotational;
  opt.fracture = scene.material;
  opt.end_time_s = 400e-6;
  long steps = 0;
  std::size_t cracks = 0;
  double dt = 0.0;
  int builds = 0;
  for (auto _ : state) {
    const solver::SimulationResult r = solver::simulate(scene.model, scene.bars, scene.pulse, opt);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    steps = r.steps;
    cracks = r.cracks.size();
    dt = r.time_step_s;
    builds = r.contact_builds;
  }
  const solver::Model& m = scene.model;
  state.counters["blocks"] = m.num_blocks;
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["cracked_springs"] = static_cast<double>(cracks);
  state.counters["contact_builds"] = builds;
  state.counters["dt_over_h_c"] = dt / (scene.h / std::sqrt(m.youngs_modulus_Pa / m.density_kg_m3));
  state.counters["block_steps_per_s"] =
      benchmark::Counter(static_cast<double>(m.num_blocks) * static_cast<double>(steps),
                         benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SpecimenIIIFracture(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run_fracture(state, *scene, data::IntactInterfaces::springs);
}
void BM_SpecimenIIIFractureShared(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run_fracture(state, *scene, data::IntactInterfaces::shared_nodes);
}
// As kolsky simulate --fracture and kolsky study run it: face contact on as well.
void BM_SpecimenIIIFractureSharedFaces(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run_fracture(state, *scene, data::IntactInterfaces::shared_nodes, true);
}

// The same with co-rotational blocks (docs/solver.md "Co-rotation").
void BM_SpecimenIIIFractureSharedFacesCorotational(benchmark::State& state) {
  static std::unique_ptr<Scene> scene = specimen_iii();
  run_fracture(state, *scene, data::IntactInterfaces::shared_nodes, true, true);
}

BENCHMARK(BM_Strip)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.1);
BENCHMARK(BM_SpecimenIII)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.1);

BENCHMARK(BM_StripShared)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.1);
BENCHMARK(BM_SpecimenIIIShared)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.1);

BENCHMARK(BM_SpecimenIIIFracture)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_SpecimenIIIFractureShared)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_SpecimenIIIFractureSharedFaces)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_SpecimenIIIFractureSharedFacesCorotational)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
