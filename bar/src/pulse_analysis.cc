#include "kolsky/bar/pulse_analysis.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "kolsky/bar/dispersion.h"
#include "kolsky/bar/filter.h"
#include "kolsky/data/units.h"

namespace kolsky::bar {
namespace {
using data::units::pi;

std::string us_text(double t_s) {
  std::ostringstream s;
  s.precision(6);
  s << t_s * 1e6 << " us";
  return s.str();
}

// Linear interpolation on the record's uniform grid; the end values are held outside it.
double at_time(const std::vector<double>& x, double start_s, double dt_s, double t) {
  const double s = (t - start_s) / dt_s;
  if (s <= 0.0) return x.front();
  const double last = static_cast<double>(x.size() - 1);
  if (s >= last) return x.back();
  const auto k = static_cast<std::size_t>(s);
  const double w = s - static_cast<double>(k);
  return (1.0 - w) * x[k] + w * x[k + 1];
}

struct FirstPulse {
  double baseline = 0.0;
  double noise = 0.0;        // standard deviation of the pre-trigger samples
  double peak = 0.0;         // max |x - baseline|
  std::size_t crossing = 0;  // first sample beyond detection_fraction * peak
  int sign = 1;              // sign of the signal at the crossing
  std::size_t pretrigger = 0;
  bool found = false;
};

// Baseline from the samples before the first pulse (two passes), and the first pulse itself.
FirstPulse first_pulse(const std::vector<double>& x, double fraction) {
  FirstPulse p;
  const std::size_t n = x.size();
  std::size_t pre = std::max<std::size_t>(8, n / 20);
  pre = std::min(pre, n);
  auto mean_of = [&](std::size_t count) {
    double s = 0.0;
    for (std::size_t i = 0; i < count; ++i) s += x[i];
    return s / static_cast<double>(std::max<std::size_t>(count, 1));
  };
  p.baseline = mean_of(pre);
  for (int pass = 0; pass < 2; ++pass) {
    p.peak = 0.0;
    for (double v : x) p.peak = std::max(p.peak, std::abs(v - p.baseline));
    const double thr = fraction * p.peak;
    p.found = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(x[i] - p.baseline) > thr) {
        p.crossing = i;
        p.found = p.peak > 0.0;
        break;
      }
    }
    if (!p.found) break;
    const std::size_t guard = std::max<std::size_t>(4, p.crossing / 10);
    if (p.crossing < guard + 8) {
      pre = std::min<std::size_t>(p.crossing, pre);
      break;
    }
    pre = p.crossing - guard;
    p.baseline = mean_of(pre);
  }
  p.pretrigger = pre;
  double ss = 0.0;
  for (std::size_t i = 0; i < pre; ++i) ss += (x[i] - p.baseline) * (x[i] - p.baseline);
  p.noise = pre > 1 ? std::sqrt(ss / static_cast<double>(pre - 1)) : 0.0;
  if (p.found) p.sign = x[p.crossing] - p.baseline >= 0.0 ? 1 : -1;
  return p;
}

// Walks back from `from` while sign*x stays above `level`: the first sample of the foot.
std::size_t onset_before(const std::vector<double>& x, std::size_t from, int sign, double level) {
  std::size_t k = from;
  while (k > 0 && sign * x[k - 1] > level) --k;
  return k > 0 ? k - 1 : 0;
}

std::vector<double> cumulative_trapezoid(const std::vector<double>& rate, double dt) {
  std::vector<double> out(rate.size(), 0.0);
  for (std::size_t k = 1; k < rate.size(); ++k)
    out[k] = out[k - 1] + 0.5 * dt * (rate[k] + rate[k - 1]);
  return out;
}

bool bar_ok(const data::Bar& b) {
  return b.youngs_modulus_Pa > 0.0 && b.density_kg_m3 > 0.0 && b.diameter_m > 0.0 &&
         b.gauge_distance_m > 0.0;
}

PulseResult failure(PulseResult r, const std::string& message) {
  r.termination = PulseTermination::failure;
  r.message = message;
  return r;
}
}  // namespace

SpecimenSection cylinder_section(double diameter_m, double length_m) {
  SpecimenSection s;
  s.cross_section_m2 = pi * diameter_m * diameter_m / 4.0;
  s.length_m = length_m;
  return s;
}

SpecimenSection specimen_section(const data::Specimen& specimen) {
  SpecimenSection s;
  s.cross_section_m2 = specimen.cross_section_m2();
  s.length_m = specimen.outline.loaded_length_m();
  if (specimen.outline.shape == data::OutlineShape::disc) {
    s.disc_diameter_m = specimen.outline.diameter_m;
    s.disc_thickness_m = specimen.thickness_m;
  }
  return s;
}

const char* sign_convention_text() {
  return "compression positive: bar strains eps_i, eps_r, eps_t, face forces, specimen stress, "
         "strain and strain rate are positive in compression (x from the incident toward the "
         "transmitted bar); a tension test gives negative values";
}

bool PulseOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(detection_fraction > 0.0 && detection_fraction < 1.0))
    return fail("detection_fraction must lie in (0, 1)");
  if (!(foot_fraction > 0.0 && foot_fraction < detection_fraction))
    return fail("foot_fraction must lie in (0, detection_fraction)");
  if (lowpass_cutoff_Hz < 0.0) return fail("lowpass_cutoff_Hz must be >= 0");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (dispersion_amplitude && !dispersion_correction)
    return fail("dispersion_amplitude needs dispersion_correction (--dispersion)");
  if (windows.duration_s && !(*windows.duration_s > 0.0))
    return fail("window duration must be > 0");
  return true;
}

PulseResult analyze_pulses(const data::BarSetup& bars, const SpecimenSection& specimen,
                           const GaugeStrains& gauges, const PulseOptions& options) {
  PulseResult r;
  std::string error;
  if (!options.validate(&error)) return failure(r, "invalid options: " + error);
  if (!bar_ok(bars.incident) || !bar_ok(bars.transmitted))
    return failure(r, "bars need modulus, density, diameter and gauge distance > 0");
  if (!(specimen.cross_section_m2 > 0.0 && specimen.length_m > 0.0))
    return failure(r, "specimen cross-section and length must be > 0");
  if (!(gauges.dt_s > 0.0)) return failure(r, "gauge sample interval must be > 0");
  if (gauges.incident.size() != gauges.transmitted.size())
    return failure(r, "incident and transmitted records differ in length");
  const std::size_t n = gauges.incident.size();
  if (n < 64) return failure(r, "record too short: " + std::to_string(n) + " samples");
  if (options.dispersion_correction) {
    for (const auto* b : {&bars.incident, &bars.transmitted})
      if (!(b->poisson_ratio > 0.0 && b->poisson_ratio < 0.5))
        return failure(r, "dispersion correction needs the bars' Poisson ratio in (0, 0.5)");
  }
  const double dt = gauges.dt_s;
  const double t_first = gauges.start_s;
  const double t_last = gauges.start_s + static_cast<double>(n - 1) * dt;
  PulseSummary& sum = r.summary;

  // Baseline and polarity.
  std::vector<double> gi = gauges.incident, gt = gauges.transmitted;
  const FirstPulse pi_raw = first_pulse(gi, options.detection_fraction);
  const FirstPulse pt_raw = first_pulse(gt, options.detection_fraction);
  if (!pi_raw.found || pi_raw.peak <= 10.0 * pi_raw.noise)
    return failure(r, "no incident pulse found on the incident gauge (peak " +
                          std::to_string(pi_raw.peak) + " against noise " +
                          std::to_string(pi_raw.noise) + ")");
  if (pi_raw.pretrigger < 16)
    r.warnings.push_back({"short_pretrigger", "only " + std::to_string(pi_raw.pretrigger) +
                                                  " samples before the incident pulse for the "
                                                  "baseline"});
  if (options.remove_baseline) {
    sum.baseline_incident = pi_raw.baseline;
    sum.baseline_transmitted = pt_raw.baseline;
    for (double& v : gi) v -= pi_raw.baseline;
    for (double& v : gt) v -= pt_raw.baseline;
  }
  int mode_sign;
  if (options.polarity == Polarity::auto_detect) {
    mode_sign = -pi_raw.sign;
    r.warnings.push_back(
        {"polarity_detected",
         std::string("test mode detected as ") + (mode_sign > 0 ? "compression" : "tension") +
             " from the incident pulse's sign, assuming the gauge reads tension positive; "
             "override with the polarity option"});
  } else {
    mode_sign = options.polarity == Polarity::compression ? 1 : -1;
  }
  sum.mode = mode_sign > 0 ? TestMode::compression : TestMode::tension;
  const int s_i = mode_sign * pi_raw.sign;
  const bool transmitted_seen = pt_raw.found && pt_raw.peak > 10.0 * pt_raw.noise;
  if (!transmitted_seen)
    r.warnings.push_back({"weak_transmitted_signal",
                          "no transmitted pulse stands above 10x the noise; its sign is taken "
                          "from the incident channel"});
  const int s_t = transmitted_seen ? mode_sign * pt_raw.sign : s_i;
  if (s_t != s_i)
    r.warnings.push_back({"transmitted_polarity_inverted",
                          "the transmitted channel's first pulse has the opposite sign to the "
                          "incident channel's; the transmitted channel was inverted"});
  for (double& v : gi) v *= s_i;
  for (double& v : gt) v *= s_t;

  if (options.lowpass_cutoff_Hz > 0.0) {
    if (options.lowpass_cutoff_Hz >= 0.5 / dt)
      return failure(r, "low-pass cutoff must be below the Nyquist frequency " +
                            std::to_string(0.5 / dt) + " Hz");
    gi = lowpass_zero_phase(gi, dt, options.lowpass_cutoff_Hz);
    gt = lowpass_zero_phase(gt, dt, options.lowpass_cutoff_Hz);
    sum.lowpass = true;
    sum.lowpass_cutoff_Hz = options.lowpass_cutoff_Hz;
  }

  // Windows on the incident gauge (now in the loading sense: incident positive for m = +1).
  const double m = mode_sign;
  const double peak_i = pi_raw.peak;
  const double thr_i = options.detection_fraction * peak_i;
  const double foot_i = std::max(options.foot_fraction * peak_i, 3.0 * pi_raw.noise);
  const data::Bar& bi = bars.incident;
  const data::Bar& bt = bars.transmitted;
  const double c_nominal_i = bi.wave_speed_m_s();
  const std::size_t k0 = onset_before(gi, pi_raw.crossing, static_cast<int>(m), foot_i);
  const double round_trip_nominal = 2.0 * bi.gauge_distance_m / c_nominal_i;
  const std::size_t k_limit =
      std::min<std::size_t>(n, k0 + static_cast<std::size_t>(0.97 * round_trip_nominal / dt));
  std::size_t k_last = pi_raw.crossing;
  for (std::size_t k = pi_raw.crossing; k < k_limit; ++k)
    if (m * gi[k] > thr_i) k_last = k;
  std::size_t k_end = k_last;
  while (k_end + 1 < k_limit && m * gi[k_end + 1] > foot_i) ++k_end;
  const double incident_length = static_cast<double>(k_end - k0) * dt;

  // Reflected onset on the incident gauge, after the incident pulse.
  double peak_r = 0.0;
  for (std::size_t k = k_end; k < n; ++k) peak_r = std::max(peak_r, -m * gi[k]);
  std::optional<std::size_t> k0r;
  // Searched from 70 % of the nominal round trip on, so that ringing after the incident pulse
  // is not taken for the reflected one.
  const std::size_t k_search =
      std::max(k_end, k0 + static_cast<std::size_t>(0.7 * round_trip_nominal / dt));
  peak_r = 0.0;
  for (std::size_t k = k_search; k < n; ++k) peak_r = std::max(peak_r, -m * gi[k]);
  if (peak_r > 10.0 * pi_raw.noise) {
    for (std::size_t k = k_search; k < n; ++k) {
      if (-m * gi[k] > options.detection_fraction * peak_r) {
        const double foot_r = std::max(options.foot_fraction * peak_r, 3.0 * pi_raw.noise);
        k0r = std::max(k_search, onset_before(gi, k, static_cast<int>(-m), foot_r));
        break;
      }
    }
  }
  const double t_on_i = t_first + static_cast<double>(k0) * dt;

  // Wave speeds.
  double c_i = c_nominal_i;
  double c_t = bt.wave_speed_m_s();
  if (options.wave_speed == WaveSpeedSource::incident_reflected_delay) {
    if (!k0r)
      return failure(r, "wave speed from the incident-reflected delay: no reflected pulse found");
    const double delay = static_cast<double>(*k0r - k0) * dt;
    c_i = 2.0 * bi.gauge_distance_m / delay;
    if (bi.youngs_modulus_Pa == bt.youngs_modulus_Pa && bi.density_kg_m3 == bt.density_kg_m3)
      c_t = c_i;
    if (std::abs(c_i / c_nominal_i - 1.0) > 0.05)
      r.warnings.push_back(
          {"wave_speed_mismatch", "measured incident-bar wave speed " + std::to_string(c_i) +
                                      " m/s differs by more than 5 % from sqrt(E/rho) = " +
                                      std::to_string(c_nominal_i) + " m/s"});
  }
  sum.wave_speed_incident_m_s = c_i;
  sum.wave_speed_transmitted_m_s = c_t;
  const double lag_i = bi.gauge_distance_m / c_i;
  const double lag_t = bt.gauge_distance_m / c_t;

  // Gauge-clock starts and window length (manual values win).
  const double pre = 0.05 * incident_length;
  double g_i = options.windows.incident_start_s.value_or(t_on_i - pre);
  if (g_i < t_first) {
    r.warnings.push_back({"short_pretrigger", "incident window clipped to the record start"});
    g_i = t_first;
  }
  const double g_r = options.windows.reflected_start_s.value_or(g_i + 2.0 * lag_i);
  const double g_t = options.windows.transmitted_start_s.value_or(g_i + lag_i + lag_t);
  double window = options.windows.duration_s.value_or(incident_length + 2.0 * pre);
  if (!options.windows.duration_s && window > g_r - g_i) {
    r.warnings.push_back(
        {"pulse_overlap", "the incident pulse (" + us_text(incident_length) +
                              ") is longer than the round trip to the specimen (" +
                              us_text(g_r - g_i) +
                              "): incident and reflected overlap at the gauge; window cut to "
                              "the round trip"});
    window = g_r - g_i;
  }
  const double g_late = std::max(g_r, g_t);
  if (g_late >= t_last)
    return failure(r, "record too short: the " +
                          std::string(g_r >= g_t ? "reflected" : "transmitted") +
                          " pulse is due at its gauge at " + us_text(g_late) +
                          " but the record ends at " + us_text(t_last));
  if (g_late + window > t_last) {
    const double cut = t_last - g_late;
    if (cut < 0.5 * window)
      return failure(r, "record too short: it ends " + us_text(t_last - g_late) +
                            " after the late pulse starts, less than half its window " +
                            us_text(window));
    r.warnings.push_back(
        {"record_too_short", "record ends before the pulse windows do; window cut from " +
                                 us_text(window) + " to " + us_text(cut)});
    window = cut;
  }
  if (k0r) {
    const double measured_r = t_first + static_cast<double>(*k0r) * dt;
    if (std::abs(measured_r - (g_r + pre)) > 0.1 * incident_length &&
        !options.windows.reflected_start_s &&
        options.wave_speed == WaveSpeedSource::modulus_density)
      r.warnings.push_back(
          {"reflected_timing", "reflected onset seen at " + us_text(measured_r) +
                                   ", expected from C_b and the gauge distance at " +
                                   us_text(g_r + pre) + "; check the wave speed and distances"});
  }
  sum.incident_start_s = g_i;
  sum.reflected_start_s = g_r;
  sum.transmitted_start_s = g_t;
  sum.window_s = window;

  // Pulses on the face clock.
  const std::size_t count = static_cast<std::size_t>(std::floor(window / dt)) + 1;
  auto extract = [&](const std::vector<double>& x, double g0, double distance, const data::Bar& bar,
                     double c) {
    if (!options.dispersion_correction) {
      std::vector<double> p(count);
      for (std::size_t j = 0; j < count; ++j)
        p[j] = at_time(x, t_first, dt, g0 + static_cast<double>(j) * dt);
      return p;
    }
    const std::size_t margin = count / 8 + 8;
    std::vector<double> p(count + 2 * margin);
    for (std::size_t j = 0; j < p.size(); ++j)
      p[j] =
          at_time(x, t_first, dt, g0 + (static_cast<double>(j) - static_cast<double>(margin)) * dt);
    data::Bar b = bar;
    b.density_kg_m3 = b.youngs_modulus_Pa / (c * c);  // c_0 = the wave speed in use
    const DispersionTable table(b.poisson_ratio);
    const std::vector<double> q =
        correct_dispersion(p, dt, distance, b, table,
                           options.dispersion_amplitude ? DispersionCorrection::phase_and_amplitude
                                                        : DispersionCorrection::phase);
    return std::vector<double>(q.begin() + static_cast<std::ptrdiff_t>(margin),
                               q.begin() + static_cast<std::ptrdiff_t>(margin + count));
  };
  PulseHistories& h = r.histories;
  std::vector<double>* pulses[3] = {&h.eps_i, &h.eps_r, &h.eps_t};
#pragma omp parallel for num_threads(std::max(1, options.num_threads)) schedule(dynamic)
  for (int p = 0; p < 3; ++p) {
    if (p == 0) *pulses[p] = extract(gi, g_i, bi.gauge_distance_m, bi, c_i);
    if (p == 1) *pulses[p] = extract(gi, g_r, -bi.gauge_distance_m, bi, c_i);
    if (p == 2) *pulses[p] = extract(gt, g_t, -bt.gauge_distance_m, bt, c_t);
  }
  sum.dispersion_corrected = options.dispersion_correction;
  sum.dispersion_amplitude_corrected =
      options.dispersion_correction && options.dispersion_amplitude;

  const double t0 = g_i + lag_i;
  const double ka = bi.youngs_modulus_Pa * bi.area_m2();
  const double kt = bt.youngs_modulus_Pa * bt.area_m2();
  const double as = specimen.cross_section_m2, ls = specimen.length_m;
  const bool disc = specimen.disc_diameter_m > 0.0 && specimen.disc_thickness_m > 0.0;
  h.time_s.resize(count);
  for (auto* v : {&h.force_front_N, &h.force_back_N, &h.stress_1wave_Pa, &h.stress_2wave_Pa,
                  &h.stress_Pa, &h.strain_rate_per_s, &h.strain_rate_1wave_per_s, &h.equilibrium})
    v->resize(count);
  if (disc) h.brazilian_stress_Pa.resize(count);
  double max_avg = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    h.time_s[j] = t0 + static_cast<double>(j) * dt;
    const double f1 = ka * (h.eps_i[j] + h.eps_r[j]);
    const double f2 = kt * h.eps_t[j];
    h.force_front_N[j] = f1;
    h.force_back_N[j] = f2;
    h.stress_2wave_Pa[j] = f1 / as;
    h.stress_1wave_Pa[j] = f2 / as;
    h.stress_Pa[j] = 0.5 * (f1 + f2) / as;
    h.strain_rate_per_s[j] = (c_i * (h.eps_i[j] - h.eps_r[j]) - c_t * h.eps_t[j]) / ls;
    h.strain_rate_1wave_per_s[j] = -2.0 * c_i * h.eps_r[j] / ls;
    max_avg = std::max(max_avg, std::abs(0.5 * (f1 + f2)));
    if (disc)
      h.brazilian_stress_Pa[j] =
          2.0 * 0.5 * (f1 + f2) / (pi * specimen.disc_diameter_m * specimen.disc_thickness_m);
  }
  const double floor_avg = std::max(0.05 * max_avg, 1e-300);
  double sum_r = 0.0;
  std::size_t count_r = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double avg = 0.5 * (h.force_front_N[j] + h.force_back_N[j]);
    const double denom = (avg >= 0.0 ? 1.0 : -1.0) * std::max(std::abs(avg), floor_avg);
    h.equilibrium[j] = (h.force_front_N[j] - h.force_back_N[j]) / denom;
    if (std::abs(avg) > 0.5 * max_avg) {
      sum_r += std::abs(h.equilibrium[j]);
      ++count_r;
    }
  }
  sum.mean_abs_equilibrium = count_r ? sum_r / static_cast<double>(count_r) : 0.0;
  h.strain = cumulative_trapezoid(h.strain_rate_per_s, dt);
  h.strain_1wave = cumulative_trapezoid(h.strain_rate_1wave_per_s, dt);

  // Peak (loading sense) and the loading window.
  std::size_t kp = 0;
  for (std::size_t j = 1; j < count; ++j)
    if (m * h.stress_Pa[j] > m * h.stress_Pa[kp]) kp = j;
  sum.peak_stress_Pa = h.stress_Pa[kp];
  sum.strain_at_peak = h.strain[kp];
  sum.time_at_peak_s = h.time_s[kp];
  std::size_t ks = 0;
  while (ks < kp && m * h.stress_Pa[ks] < 0.1 * m * h.stress_Pa[kp]) ++ks;
  sum.loading_start_s = h.time_s[ks];
  sum.mean_strain_rate_per_s = kp > ks
                                   ? (h.strain[kp] - h.strain[ks]) / (h.time_s[kp] - h.time_s[ks])
                                   : h.strain_rate_per_s[kp];
  if (disc) {
    for (double v : h.brazilian_stress_Pa)
      if (m * v > m * sum.peak_brazilian_stress_Pa) sum.peak_brazilian_stress_Pa = v;
  }
  r.termination = PulseTermination::success;
  r.message = "analysed " + std::to_string(count) + " samples per pulse";
  return r;
}

}  // namespace kolsky::bar
