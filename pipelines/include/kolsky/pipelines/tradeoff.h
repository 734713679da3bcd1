#pragma once
// `kolsky tradeoff`: accuracy against speed, measured on generated cases (docs/tradeoff.md).
//
// (a) The solver's element size. The scenario is simulated with brittle fracture on at each
//     element size; the finest is the reference. For each run:
//       - gauge-pulse error: the reflected record (incident gauge, incident wave removed) and
//         the transmitted record (transmitted gauge), both from 1D bar theory
//         (bar::gauge_signals, bar strains, compression positive) on a common time base
//         covering face times [0, end time],
//         e_r = RMS(r - r_ref) / max|r_ref|, e_t = RMS(t - t_ref) / max|t_ref|, and the
//         combined e = sqrt((sum (r - r_ref)^2 + sum (t - t_ref)^2) / 2 n) / max(peaks);
//       - crack-initiation time: time of the first broken semi-spring (PAPER.md Eqs. 3-6),
//         and its difference to the reference's;
//       - wall and CPU time of the simulation (meshing and model building apart).
// (b) The DIC's subset radius and interpolation. A speckle pair from the dic module's
//     generator (an analytic pattern rendered at exactly displaced material points, never by
//     interpolating an image) with a known smooth displacement field (translation plus a
//     sinusoid, so that large subsets meet shape-function bias and small ones meet noise);
//     RMS error of (u, v) against the exact field over valid points whose subsets are whole,
//     against valid points per second of Correlator::correlate (wall and CPU).
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/dic/bspline.h"

namespace kolsky::pipelines {

struct TradeoffOptions {
  // (a) Element sizes (m); the smallest is the reference. At least two, all distinct.
  std::vector<double> element_sizes_m = {4e-3, 3e-3, 2e-3, 1.5e-3, 1e-3};
  double end_time_s = 100e-6;  // simulated time of every run
  // Common time base of the gauge comparison (s).
  double gauge_compare_interval_s = 1e-7;
  // (b) DIC cases: every radius with every interpolation.
  std::vector<int> subset_radii_px = {8, 12, 16, 20, 24};
  std::vector<dic::Interpolation> interpolations = {dic::Interpolation::biquintic,
                                                    dic::Interpolation::bicubic};
  int dic_image_px = 512;  // square speckle images
  int dic_spacing_px = 6;
  double dic_noise_fraction = 0.01;  // Gaussian camera noise (fraction of full scale)
  int dic_bit_depth = 10;
  // The exact field: translation plus u = a_u sin(2 pi (k . X) / wavelength), likewise v.
  double dic_translation_u_px = 0.35, dic_translation_v_px = -0.2;
  double dic_sine_u_px = 0.6, dic_sine_v_px = 0.3;
  double dic_wavelength_px = 128.0;
  int num_threads = 1;
  std::function<void(const std::string&)> progress;  // one line per step, may be empty
  // Progress within the solver run in hand, may be empty: (run label, simulated time, end time,
  // in s) about every 200 solver steps.
  std::function<void(const std::string& run, double done, double total)> run_progress;
  // Ctrl-C (pipelines/progress.h): passed into every solver run and checked between runs; when
  // set, the result comes back as TradeoffTermination::interrupted with the rows done so far.
  const std::atomic<bool>* interrupt = nullptr;

  // The plan of `kolsky tradeoff --quick`: coarse sizes and short runs, well under a minute.
  static TradeoffOptions quick();
  bool validate(std::string* error) const;
};

struct ElementSizeRun {
  double element_size_m = 0.0;
  bool reference = false;
  bool ok = false;  // the simulation finished
  std::string message;
  int blocks = 0;
  int semi_springs = 0;
  double time_step_s = 0.0;
  int steps = 0;
  double mesh_wall_s = 0.0;        // meshing and model building
  double wall_s = 0.0;             // the simulation
  double cpu_s = 0.0;              // CPU time of the process during the simulation (all threads)
  double reflected_error = 0.0;    // relative to the reference's peak
  double transmitted_error = 0.0;  // relative to the reference's peak
  double gauge_error = 0.0;        // combined, see above
  double peak_reflected_strain = 0.0, peak_transmitted_strain = 0.0;  // max |.| of this run
  int broken_springs = 0, tension_breaks = 0, shear_breaks = 0;
  double crack_initiation_s = 0.0;             // NaN when no spring broke
  double crack_initiation_difference_s = 0.0;  // to the reference; NaN when either has none
  // The compared records on the common time base (face time t_k = k * interval).
  std::vector<double> reflected_record, transmitted_record;
};

struct DicRun {
  dic::Interpolation interpolation = dic::Interpolation::biquintic;
  int subset_radius_px = 0;
  int spacing_px = 0;
  int points = 0;             // grid points
  int valid_points = 0;       // valid, counted for the speed
  int compared_points = 0;    // valid with a whole subset, counted for the error
  double rms_error_px = 0.0;  // sqrt(mean(du^2 + dv^2)) over compared points
  double max_error_px = 0.0;
  double wall_s = 0.0, cpu_s = 0.0;
  double points_per_s = 0.0;      // valid points per wall second
  double points_per_cpu_s = 0.0;  // valid points per CPU second of the process
};

enum class TradeoffTermination {
  success,      // every case ran
  partial,      // some runs failed; they are rows with ok == false
  failed,       // nothing to compare (the reference failed)
  interrupted,  // stopped by TradeoffOptions::interrupt; the rows so far, errors not computed
};
const char* tradeoff_termination_name(TradeoffTermination t);

struct TradeoffResult {
  TradeoffTermination termination = TradeoffTermination::failed;
  std::string message;
  std::string scenario_name;
  int num_threads = 1;
  double gauge_compare_interval_s = 0.0;
  double end_time_s = 0.0;
  std::vector<ElementSizeRun> solver;  // in the order of the options
  std::vector<DicRun> dic;
  std::string load_before, load_after;  // /proc/loadavg around the measurement
};

// Runs both studies. Throws data::InputError when the options do not validate.
TradeoffResult run_tradeoff(const data::Scenario& scenario, const TradeoffOptions& options);

struct TradeoffFiles {
  std::filesystem::path html;  // tradeoff.html: self-contained, inline SVG
  std::filesystem::path solver_csv, dic_csv, gauges_csv;
  std::vector<std::filesystem::path> figures;  // figures/*.svg, the same charts as files
};

// Column names of the CSV files (the order written).
const std::vector<std::string>& solver_csv_columns();
const std::vector<std::string>& dic_csv_columns();

// Writes the page, the CSV files and the figures into out_dir (created). Throws
// data::CaseFileError when a file cannot be written.
TradeoffFiles write_tradeoff(const TradeoffResult& result, const std::filesystem::path& out_dir);

}  // namespace kolsky::pipelines
