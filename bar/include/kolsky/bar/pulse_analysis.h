#pragma once
// SHPB gauge analysis: from the two bar gauges' strain records to the specimen's stress,
// strain and strain rate (PAPER.md Eqs. 11-13), docs/pulses.md.
//
// Sign convention (as bar_coupling.h): x from the incident bar toward the transmitted bar;
// compression positive in bar strains, face forces, specimen stress, strain and strain rate.
// A tension test therefore gives negative stress and strain. Gauge records enter in the gauge's
// own sense (a strain gauge reads tension positive); the polarity step maps them onto the
// convention (Options::polarity).
//
// Pulses at the faces, from gauge distances x_g and wave speeds C (bar_coupling.h):
//   eps_i(T) = g_inc(T - x_gi / C_i),  eps_r(T) = g_inc(T + x_gi / C_i),
//   eps_t(T) = g_tra(T + x_gt / C_t)   (T on the face clock; g the gauge records)
// Face forces F1 = E_i A_i (eps_i + eps_r), F2 = E_t A_t eps_t; face velocities
// v1 = C_i (eps_i - eps_r), v2 = C_t eps_t.
//   3-wave: sigma = (F1 + F2) / (2 A_s)   [Eq. 11],  rate = (v1 - v2) / L_s   [Eq. 13],
//           strain = integral of rate      [Eq. 12]
//   2-wave (front face): sigma = F1 / A_s
//   1-wave (back face):  sigma = F2 / A_s, rate = -2 C_i eps_r / L_s (assumes equilibrium)
//   equilibrium R = (F1 - F2) / F_avg, F_avg = (F1 + F2) / 2 (denominator floored at 5 % of
//   max |F_avg| so that R stays bounded before the pulse arrives)
//   Brazilian disc: sigma_t = 2 F_avg / (pi D t).
#include <optional>
#include <string>
#include <vector>

#include "kolsky/bar/warning.h"
#include "kolsky/data/bars.h"
#include "kolsky/data/specimen.h"

namespace kolsky::bar {

// What Eqs. (11)-(13) need of the specimen.
struct SpecimenSection {
  double cross_section_m2 = 0.0;  // A_s
  double length_m = 0.0;          // L_s, along the loading axis
  // Disc loaded on its diameter (Brazilian): 2P/(pi D t) reported when both are > 0.
  double disc_diameter_m = 0.0;
  double disc_thickness_m = 0.0;
};
// A cylinder loaded along its axis.
SpecimenSection cylinder_section(double diameter_m, double length_m);
// A scenario specimen: a disc is Brazilian (A_s = D t, L_s = D); a rectangle uses
// A_s = height * thickness, L_s = length (data::Specimen::cross_section_m2, loaded_length_m).
SpecimenSection specimen_section(const data::Specimen& specimen);

// The two gauges' strains on a common uniform time base t_k = start_s + k dt_s, in the gauge
// sense (tension positive).
struct GaugeStrains {
  double start_s = 0.0;
  double dt_s = 0.0;
  std::vector<double> incident;     // incident-bar gauge (incident + reflected waves)
  std::vector<double> transmitted;  // transmitted-bar gauge
};

// Which test this is. Auto: the incident pulse's sign, assuming the gauge reads tension
// positive (negative incident pulse: compression). Compression / tension: the given test mode;
// each channel's sign is then chosen so that its first pulse has the mode's sign.
enum class Polarity { auto_detect, compression, tension };
enum class TestMode { compression, tension };

enum class WaveSpeedSource {
  modulus_density,           // C = sqrt(E / rho) of each bar
  incident_reflected_delay,  // C_i = 2 x_gi / (reflected onset - incident onset)
};

// Gauge-clock start times and the window length; each replaces automatic detection when set.
struct ManualWindows {
  std::optional<double> incident_start_s;
  std::optional<double> reflected_start_s;
  std::optional<double> transmitted_start_s;
  std::optional<double> duration_s;
};

struct PulseOptions {
  Polarity polarity = Polarity::auto_detect;
  bool remove_baseline = true;  // subtract the mean of each channel's pre-trigger samples
  // A pulse is detected where |signal| first exceeds this fraction of the channel's peak; its
  // onset is where the signal last stood below foot_fraction of the peak before that.
  double detection_fraction = 0.1;
  double foot_fraction = 0.02;
  ManualWindows windows;
  double lowpass_cutoff_Hz = 0.0;  // 0: no filter; else zero-phase Butterworth (filter.h)
  bool dispersion_correction = false;
  // With dispersion_correction: also the mean-to-surface strain factor of the first mode
  // (dispersion.h, DispersionCorrection::phase_and_amplitude).
  bool dispersion_amplitude = false;
  WaveSpeedSource wave_speed = WaveSpeedSource::modulus_density;
  int num_threads = 1;  // OpenMP threads for the three pulses' extraction and correction

  bool validate(std::string* error) const;
};

// Histories on the face clock, one value per sample of the analysis window.
struct PulseHistories {
  std::vector<double> time_s;
  std::vector<double> eps_i, eps_r, eps_t;  // at the faces
  std::vector<double> force_front_N, force_back_N;
  std::vector<double> stress_1wave_Pa, stress_2wave_Pa, stress_Pa;  // stress_Pa: 3-wave
  std::vector<double> strain, strain_1wave;                         // strain: 3-wave
  std::vector<double> strain_rate_per_s, strain_rate_1wave_per_s;
  std::vector<double> equilibrium;
  std::vector<double> brazilian_stress_Pa;  // empty unless the specimen is a disc
};

struct PulseSummary {
  TestMode mode = TestMode::compression;
  double wave_speed_incident_m_s = 0.0;
  double wave_speed_transmitted_m_s = 0.0;
  double baseline_incident = 0.0;  // removed offsets, gauge sense
  double baseline_transmitted = 0.0;
  double incident_start_s = 0.0;     // gauge clock
  double reflected_start_s = 0.0;    // gauge clock
  double transmitted_start_s = 0.0;  // gauge clock
  double window_s = 0.0;
  // Peak of the 3-wave stress in the loading sense (signed by the convention), the strain and
  // face-clock time there; mean strain rate from 10 % of the peak stress up to the peak.
  double peak_stress_Pa = 0.0;
  double strain_at_peak = 0.0;
  double time_at_peak_s = 0.0;
  double mean_strain_rate_per_s = 0.0;
  double loading_start_s = 0.0;
  double peak_brazilian_stress_Pa = 0.0;  // 0 unless a disc
  // Mean |R| where |F_avg| > half its maximum.
  double mean_abs_equilibrium = 0.0;
  bool lowpass = false;
  double lowpass_cutoff_Hz = 0.0;
  bool dispersion_corrected = false;
  bool dispersion_amplitude_corrected = false;
};

enum class PulseTermination { success, failure };

struct PulseResult {
  PulseTermination termination = PulseTermination::failure;
  std::string message;
  std::vector<Warning> warnings;
  PulseHistories histories;
  PulseSummary summary;
};

// The sign convention as one sentence, for outputs.
const char* sign_convention_text();

// Runs the whole processing (docs/pulses.md): baseline, polarity, optional filter, windows,
// wave speed, shifting (and dispersion correction) to the faces, Eqs. (11)-(13).
// A failed analysis (no pulse found, record too short) is a result with termination failure.
PulseResult analyze_pulses(const data::BarSetup& bars, const SpecimenSection& specimen,
                           const GaugeStrains& gauges, const PulseOptions& options);

}  // namespace kolsky::bar
