// SHPB with an elastic rectangle between the bars: the simulated gauge records, put through
// the one-dimensional analysis (PAPER.md Eqs. 11-13, computed here from the records alone),
// give back the specimen's modulus, and the specimen reaches stress equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/solver/simulate.h"
#include "solver_test_util.h"

namespace kolsky::solver {
namespace {

double sample(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const double dt = t[1] - t[0];
  const auto k = static_cast<std::size_t>((x - t.front()) / dt);
  const double w = (x - t[k]) / dt;
  return (1 - w) * v[k] + w * v[std::min(k + 1, v.size() - 1)];
}

constexpr double kModulusTolerance = 0.05;
constexpr double kLength = 0.01, kHeight = 0.02, kThickness = 0.02, kGauge = 0.5;

// Least-squares slope of stress against strain between 20 % and 80 % of the peak, loading.
double loading_modulus(const std::vector<double>& stress, const std::vector<double>& strain) {
  const std::size_t peak = std::max_element(stress.begin(), stress.end()) - stress.begin();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 0; k < peak; ++k) {
    if (stress[k] < 0.2 * stress[peak] || stress[k] > 0.8 * stress[peak]) continue;
    sx += strain[k];
    sy += stress[k];
    sxx += strain[k] * strain[k];
    sxy += strain[k] * stress[k];
    ++n;
  }
  EXPECT_GT(n, 20);
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

struct ShpbRun {
  Model model;
  data::BarSetup bars;
  SimulationResult result;
};

ShpbRun run_elastic_rectangle() {
  const data::Material mat = testing::granite();
  const data::MeshSettings ms = testing::mesh_settings(2e-3);
  const Mesh mesh = mesh_specimen(testing::rectangle(kLength, kHeight, kThickness), ms);
  ShpbRun run{build_model(mesh, mat, ms, kThickness), testing::steel_bars(kGauge), {}};
  data::IncidentPulse pulse;
  pulse.shape = data::PulseShape::trapezoid;
  pulse.peak_Pa = 20e6;
  pulse.duration_s = 100e-6;
  pulse.rise_s = 40e-6;
  SimulationOptions opt;
  opt.end_time_s = 150e-6;
  for (int k = 0; k <= 15; ++k) opt.output_times_s.push_back(k * 10e-6);
  run.result = simulate(run.model, run.bars, pulse, opt);
  return run;
}

TEST(Shpb, ElasticRectangleGaugesGiveBackTheModulusAndEquilibrium) {
  constexpr double kEquilibriumTolerance = 0.05;
  constexpr double kEnergyBalanceTolerance = 0.01;  // of the work done by the bars
  const double length = kLength, height = kHeight, thickness = kThickness, gauge = kGauge;
  const data::Material mat = testing::granite();
  const ShpbRun run = run_elastic_rectangle();
  const data::BarSetup& bars = run.bars;
  const SimulationResult& r = run.result;
  const double end_time = 150e-6;
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& g = r.gauges;
  ASSERT_GT(g.time_s.size(), 100u);

  // Eqs. (11)-(13) on the face clock from the two gauge records alone (compression positive).
  const double cb = std::sqrt(bars.incident.youngs_modulus_Pa / bars.incident.density_kg_m3);
  const double lag = gauge / cb;
  const double ab = bars.incident.area_m2(), eb = bars.incident.youngs_modulus_Pa;
  const double as = height * thickness;
  const double step = 1e-7;
  std::vector<double> stress, strain, f1, f2;
  double eps_s = 0.0;
  for (double t = 0.0; t <= end_time; t += step) {
    const double ei = sample(g.time_s, g.incident_gauge, t - lag);
    const double er = sample(g.time_s, g.incident_gauge, t + lag);
    const double et = sample(g.time_s, g.transmitted_gauge, t + lag);
    stress.push_back(ab / (2 * as) * eb * (ei + er + et));
    eps_s += cb / length * (ei - er - et) * step;
    strain.push_back(eps_s);
    f1.push_back(eb * ab * (ei + er));
    f2.push_back(eb * ab * et);
  }
  const std::size_t peak = std::max_element(stress.begin(), stress.end()) - stress.begin();
  ASSERT_GT(stress[peak], 1e6);
  const double modulus = loading_modulus(stress, strain);
  EXPECT_NEAR(modulus / mat.youngs_modulus_Pa, 1.0, kModulusTolerance);

  // Equilibrium: |F1 - F2| / F_avg where F_avg exceeds half its maximum.
  const double fmax = 0.5 * (f1[peak] + f2[peak]);
  double worst = 0.0;
  for (std::size_t k = 0; k < f1.size(); ++k) {
    const double avg = 0.5 * (f1[k] + f2[k]);
    if (avg > 0.5 * fmax) worst = std::max(worst, std::abs(f1[k] - f2[k]) / avg);
  }
  EXPECT_LT(worst, kEquilibriumTolerance);

  // Energy account: stored + dissipated = work of the bars.
  double work = 0.0;
  for (const auto& f : r.frames) {
    work = std::max(work, f.energy.work_bars_J);
    EXPECT_NEAR(f.energy.balance_J(), 0.0, kEnergyBalanceTolerance * std::max(work, 1e-30))
        << "t = " << f.time_s;
  }
  EXPECT_GT(work, 0.0);
  std::printf("modulus %.4g GPa (E %.4g GPa), worst equilibrium %.3g, dt %.3g s, steps %d\n",
              modulus / 1e9, mat.youngs_modulus_Pa / 1e9, worst, r.time_step_s, r.steps);
}

// The same records through the bar module's analysis (what `kolsky pulses` runs), given in the
// gauge's own sense (tension positive) as a real shot's records are.
TEST(Shpb, BarModuleAnalysisOfTheSimulatedGaugesGivesTheModulus) {
  const ShpbRun run = run_elastic_rectangle();
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  const auto& g = run.result.gauges;
  bar::GaugeStrains strains;
  strains.start_s = g.time_s.front();
  strains.dt_s = g.time_s[1] - g.time_s[0];
  for (std::size_t k = 0; k < g.time_s.size(); ++k) {
    strains.incident.push_back(-g.incident_gauge[k]);
    strains.transmitted.push_back(-g.transmitted_gauge[k]);
  }
  const data::Specimen specimen = testing::rectangle(kLength, kHeight, kThickness);
  bar::PulseOptions options;
  options.remove_baseline = false;
  const bar::PulseResult p =
      bar::analyze_pulses(run.bars, bar::specimen_section(specimen), strains, options);
  ASSERT_EQ(p.termination, bar::PulseTermination::success) << p.message;
  std::printf(
      "window %zu samples, %.3g s; peak %.4g Pa at %.3g s, strain %.4g; starts %.4g %.4g %.4g\n",
      p.histories.stress_Pa.size(), p.summary.window_s, p.summary.peak_stress_Pa,
      p.summary.time_at_peak_s, p.summary.strain_at_peak, p.summary.incident_start_s,
      p.summary.reflected_start_s, p.summary.transmitted_start_s);
  const double modulus = loading_modulus(p.histories.stress_Pa, p.histories.strain);
  EXPECT_NEAR(modulus / testing::granite().youngs_modulus_Pa, 1.0, kModulusTolerance);
  std::printf("bar module: modulus %.4g GPa\n", modulus / 1e9);
}

}  // namespace
}  // namespace kolsky::solver
