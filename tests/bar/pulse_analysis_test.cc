// Gauge analysis against synthetic shots from 1D theory (synthetic_shot.h): a linear elastic
// and a nonlinear quasi-static specimen, and balanced / unbalanced mass-spring specimens.
#include "kolsky/bar/pulse_analysis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "synthetic_shot.h"

namespace kolsky::bar {
namespace {
using testing::chain_shot;
using testing::quasi_static_shot;
using testing::record;
using testing::steel_bars;
using testing::trapezoid;

// Issue 3: recovered histories within 1 % of their peak, modulus within 2 %.
constexpr double kHistoryTolerance = 0.01;
constexpr double kModulusTolerance = 0.02;
constexpr double kAmplitude = 5e-4;  // incident strain
constexpr double kNoise = 1e-3 * kAmplitude;

double peak_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

struct Errors {
  double stress = 0.0, strain = 0.0, rate = 0.0;
  double stress_peak = 0.0, strain_peak = 0.0, rate_peak = 0.0;
};

// Max deviation of the recovered 3-wave histories from the truth, over the analysis window.
Errors compare(const PulseResult& r, const testing::Truth& truth) {
  Errors e;
  const auto& h = r.histories;
  for (std::size_t j = 0; j < h.time_s.size(); ++j) {
    const double t = h.time_s[j];
    e.stress = std::max(e.stress, std::abs(h.stress_Pa[j] - truth.at(truth.stress, t)));
    e.strain = std::max(e.strain, std::abs(h.strain[j] - truth.at(truth.strain, t)));
    e.rate = std::max(e.rate, std::abs(h.strain_rate_per_s[j] - truth.at(truth.strain_rate, t)));
  }
  e.stress_peak = peak_abs(truth.stress);
  e.strain_peak = peak_abs(truth.strain);
  e.rate_peak = peak_abs(truth.strain_rate);
  return e;
}

// Least-squares slope of stress against strain where stress lies in [lo, hi] of its peak,
// before the peak.
double fitted_modulus(const PulseHistories& h, double lo, double hi) {
  const std::size_t kp = static_cast<std::size_t>(
      std::max_element(h.stress_Pa.begin(), h.stress_Pa.end()) - h.stress_Pa.begin());
  const double peak = h.stress_Pa[kp];
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t j = 0; j < kp; ++j) {
    const double s = h.stress_Pa[j];
    if (s < lo * peak || s > hi * peak) continue;
    sx += h.strain[j];
    sy += s;
    sxx += h.strain[j] * h.strain[j];
    sxy += h.strain[j] * s;
    ++n;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

const SpecimenSection kCylinder = cylinder_section(0.010, 0.005);

auto incident_pulse() {
  return [](double t) { return trapezoid(t, kAmplitude, 20e-6, 150e-6); };
}

TEST(PulseAnalysis, LinearElasticSpecimenRecovered) {
  const auto bars = steel_bars();
  constexpr double kModulus = 5e9;
  const auto shot = quasi_static_shot(
      bars, kCylinder, [](double e) { return kModulus * e; }, incident_pulse(), 900e-6, 0.02e-6);
  const GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.2e-6, 3e-5, -2e-5, kNoise, 7);
  const PulseResult r = analyze_pulses(bars, kCylinder, g, PulseOptions{});
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  EXPECT_EQ(r.summary.mode, TestMode::compression);
  EXPECT_TRUE(has_warning(r.warnings, "polarity_detected"));
  const Errors e = compare(r, shot.truth);
  EXPECT_LT(e.stress, kHistoryTolerance * e.stress_peak);
  EXPECT_LT(e.strain, kHistoryTolerance * e.strain_peak);
  EXPECT_LT(e.rate, kHistoryTolerance * e.rate_peak);
  EXPECT_NEAR(fitted_modulus(r.histories, 0.2, 0.8), kModulus, kModulusTolerance * kModulus);
  // Compression positive: incident and transmitted positive, reflected tensile (negative).
  EXPECT_GT(*std::max_element(r.histories.eps_i.begin(), r.histories.eps_i.end()), 0.0);
  EXPECT_LT(*std::min_element(r.histories.eps_r.begin(), r.histories.eps_r.end()), 0.0);
  EXPECT_GT(r.summary.peak_stress_Pa, 0.0);
  EXPECT_GT(r.summary.strain_at_peak, 0.0);
  EXPECT_NEAR(r.summary.peak_stress_Pa, e.stress_peak, kHistoryTolerance * e.stress_peak);
  // Baselines removed: the offsets were added in the gauge sense.
  EXPECT_NEAR(r.summary.baseline_incident, 3e-5, 1e-6);
  EXPECT_NEAR(r.summary.baseline_transmitted, -2e-5, 1e-6);
}

TEST(PulseAnalysis, NonlinearSpecimenRecovered) {
  const auto bars = steel_bars(0.5, 0.7);
  constexpr double kModulus = 10e9, kSaturation = 150e6;
  auto law = [](double e) { return kSaturation * std::tanh(kModulus * e / kSaturation); };
  const auto shot = quasi_static_shot(bars, kCylinder, law, incident_pulse(), 900e-6, 0.02e-6);
  const GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.1e-6, -1e-5, 4e-5, kNoise, 11);
  const PulseResult r = analyze_pulses(bars, kCylinder, g, PulseOptions{});
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  const Errors e = compare(r, shot.truth);
  EXPECT_LT(e.stress, kHistoryTolerance * e.stress_peak);
  EXPECT_LT(e.strain, kHistoryTolerance * e.strain_peak);
  EXPECT_LT(e.rate, kHistoryTolerance * e.rate_peak);
  // The recovered curve follows the law at the recovered strain.
  const auto& h = r.histories;
  double worst = 0.0;
  for (std::size_t j = 0; j < h.time_s.size(); ++j)
    worst = std::max(worst, std::abs(h.stress_Pa[j] - law(h.strain[j])));
  EXPECT_LT(worst, kHistoryTolerance * e.stress_peak);
  // The 1- and 2-wave stresses agree with the 3-wave one for this balanced specimen.
  for (std::size_t j = 0; j < h.time_s.size(); ++j) {
    EXPECT_NEAR(h.stress_1wave_Pa[j], h.stress_Pa[j], 2 * kHistoryTolerance * e.stress_peak);
    EXPECT_NEAR(h.stress_2wave_Pa[j], h.stress_Pa[j], 2 * kHistoryTolerance * e.stress_peak);
  }
}

TEST(PulseAnalysis, TensionShotGivesNegativeStress) {
  const auto bars = steel_bars();
  constexpr double kModulus = 5e9;
  auto tensile = [](double t) { return -trapezoid(t, kAmplitude, 20e-6, 150e-6); };
  const auto shot = quasi_static_shot(
      bars, kCylinder, [](double e) { return kModulus * e; }, tensile, 900e-6, 0.02e-6);
  const GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, kNoise, 3);
  const PulseResult r = analyze_pulses(bars, kCylinder, g, PulseOptions{});
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  EXPECT_EQ(r.summary.mode, TestMode::tension);
  EXPECT_LT(r.summary.peak_stress_Pa, 0.0);
  EXPECT_LT(r.summary.strain_at_peak, 0.0);
  const Errors e = compare(r, shot.truth);
  EXPECT_LT(e.stress, kHistoryTolerance * e.stress_peak);
}

TEST(PulseAnalysis, PolarityOverrideHandlesInvertedWiring) {
  // An amplifier that inverts both channels: the compression incident pulse reads positive.
  const auto bars = steel_bars();
  const auto shot = quasi_static_shot(
      bars, kCylinder, [](double e) { return 5e9 * e; }, incident_pulse(), 900e-6, 0.02e-6);
  GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, kNoise, 5);
  for (double& v : g.incident) v = -v;
  for (double& v : g.transmitted) v = -v;
  PulseOptions auto_opts;
  EXPECT_EQ(analyze_pulses(bars, kCylinder, g, auto_opts).summary.mode, TestMode::tension);
  PulseOptions opts;
  opts.polarity = Polarity::compression;
  const PulseResult r = analyze_pulses(bars, kCylinder, g, opts);
  ASSERT_EQ(r.termination, PulseTermination::success);
  EXPECT_EQ(r.summary.mode, TestMode::compression);
  const Errors e = compare(r, shot.truth);
  EXPECT_LT(e.stress, kHistoryTolerance * e.stress_peak);
}

TEST(PulseAnalysis, EquilibriumRatioBalancedAndUnbalanced) {
  const auto bars = steel_bars();
  // Short stiff specimen, slow rise: balanced.
  const SpecimenSection short_spec = cylinder_section(0.010, 0.004);
  const auto balanced = chain_shot(
      bars, short_spec, 20e9, 2700.0, 20,
      [](double t) { return trapezoid(t, kAmplitude, 40e-6, 120e-6); }, 500e-6, 0.01e-6);
  const GaugeStrains gb = record(bars, balanced, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, kNoise, 1);
  const PulseResult rb = analyze_pulses(bars, short_spec, gb, PulseOptions{});
  ASSERT_EQ(rb.termination, PulseTermination::success) << rb.message;
  constexpr double kBalanced = 0.05, kUnbalanced = 0.3;
  EXPECT_LT(rb.summary.mean_abs_equilibrium, kBalanced);
  // Long soft specimen, short sharp pulse: the back face lags the front by the transit time.
  const SpecimenSection long_spec = cylinder_section(0.012, 0.030);
  const auto unbalanced = chain_shot(
      bars, long_spec, 3e9, 1200.0, 40,
      [](double t) { return trapezoid(t, kAmplitude, 5e-6, 10e-6); }, 500e-6, 0.01e-6);
  // Noise-free: the soft specimen's face forces are small differences of bar strains.
  const GaugeStrains gu = record(bars, unbalanced, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, 0.0, 2);
  const PulseResult ru = analyze_pulses(bars, long_spec, gu, PulseOptions{});
  ASSERT_EQ(ru.termination, PulseTermination::success) << ru.message;
  EXPECT_GT(ru.summary.mean_abs_equilibrium, kUnbalanced);
  // Face forces match the chain's own within 1 % of peak in both shots.
  for (const auto* pair : {&rb, &ru}) {
    const auto& shot = pair == &rb ? balanced : unbalanced;
    const auto& h = pair->histories;
    const double peak = peak_abs(shot.truth.force_front);
    for (std::size_t j = 0; j < h.time_s.size(); ++j) {
      EXPECT_NEAR(h.force_front_N[j], shot.truth.at(shot.truth.force_front, h.time_s[j]),
                  kHistoryTolerance * peak);
      EXPECT_NEAR(h.force_back_N[j], shot.truth.at(shot.truth.force_back, h.time_s[j]),
                  kHistoryTolerance * peak);
    }
  }
}

TEST(PulseAnalysis, MeasuredWaveSpeedFromReflectedDelay) {
  const auto bars = steel_bars();
  const auto shot = quasi_static_shot(
      bars, kCylinder, [](double e) { return 5e9 * e; }, incident_pulse(), 900e-6, 0.02e-6);
  const GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.1e-6, 0.0, 0.0, kNoise, 9);
  PulseOptions opts;
  opts.wave_speed = WaveSpeedSource::incident_reflected_delay;
  const PulseResult r = analyze_pulses(bars, kCylinder, g, opts);
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  // Onsets are found to about a sample each; the specimen delays the reflected foot a little.
  constexpr double kSpeedTolerance = 0.01;
  EXPECT_NEAR(r.summary.wave_speed_incident_m_s, bars.incident.wave_speed_m_s(),
              kSpeedTolerance * bars.incident.wave_speed_m_s());
}

TEST(PulseAnalysis, BrazilianDiscStress) {
  const auto bars = steel_bars();
  SpecimenSection disc;
  disc.disc_diameter_m = 0.040;
  disc.disc_thickness_m = 0.020;
  disc.cross_section_m2 = disc.disc_diameter_m * disc.disc_thickness_m;
  disc.length_m = disc.disc_diameter_m;
  const auto shot = quasi_static_shot(
      bars, disc, [](double e) { return 2e9 * e; }, incident_pulse(), 900e-6, 0.02e-6);
  const GaugeStrains g = record(bars, shot, -300e-6, 900e-6, 0.2e-6, 0.0, 0.0, kNoise, 4);
  const PulseResult r = analyze_pulses(bars, disc, g, PulseOptions{});
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  ASSERT_EQ(r.histories.brazilian_stress_Pa.size(), r.histories.time_s.size());
  double peak_force = 0.0;
  for (double f : shot.truth.force_front) peak_force = std::max(peak_force, f);
  const double expected = 2.0 * peak_force / (testing::kPi * 0.040 * 0.020);
  EXPECT_NEAR(r.summary.peak_brazilian_stress_Pa, expected, kHistoryTolerance * expected);
}

TEST(PulseAnalysis, RecordTooShortIsAFailureResult) {
  const auto bars = steel_bars();
  const auto shot = quasi_static_shot(
      bars, kCylinder, [](double e) { return 5e9 * e; }, incident_pulse(), 900e-6, 0.02e-6);
  // Ends before the reflected pulse reaches the gauge (2 x 0.6 m / 5048 m/s = 238 us).
  const GaugeStrains g = record(bars, shot, -300e-6, 200e-6, 0.2e-6, 0.0, 0.0, kNoise, 4);
  const PulseResult r = analyze_pulses(bars, kCylinder, g, PulseOptions{});
  EXPECT_EQ(r.termination, PulseTermination::failure);
  EXPECT_NE(r.message.find("record too short"), std::string::npos) << r.message;
  // Ends inside the reflected window: analysed, with a named warning.
  const GaugeStrains g2 = record(bars, shot, -300e-6, 260e-6, 0.2e-6, 0.0, 0.0, kNoise, 4);
  const PulseResult r2 = analyze_pulses(bars, kCylinder, g2, PulseOptions{});
  EXPECT_EQ(r2.termination, PulseTermination::success) << r2.message;
  EXPECT_TRUE(has_warning(r2.warnings, "record_too_short"));
}

TEST(PulseAnalysis, NoPulseIsAFailureResult) {
  const auto bars = steel_bars();
  GaugeStrains g;
  g.dt_s = 1e-7;
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss(0.0, 1e-6);
  for (int k = 0; k < 2000; ++k) {
    g.incident.push_back(gauss(rng));
    g.transmitted.push_back(gauss(rng));
  }
  const PulseResult r = analyze_pulses(bars, kCylinder, g, PulseOptions{});
  EXPECT_EQ(r.termination, PulseTermination::failure);
}

TEST(PulseAnalysis, OptionsValidate) {
  PulseOptions o;
  std::string error;
  EXPECT_TRUE(o.validate(&error));
  o.detection_fraction = 1.5;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_FALSE(error.empty());
  PulseOptions amplitude_alone;
  amplitude_alone.dispersion_amplitude = true;  // needs dispersion_correction
  EXPECT_FALSE(amplitude_alone.validate(&error));
  EXPECT_NE(error.find("dispersion_correction"), std::string::npos) << error;
  amplitude_alone.dispersion_correction = true;
  EXPECT_TRUE(amplitude_alone.validate(&error));
}

}  // namespace
}  // namespace kolsky::bar
