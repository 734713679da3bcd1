#pragma once
// Fits free parameters so that a ForwardModel reproduces Measurements (docs/calibration.md).
// Ceres trust-region least squares with bounds, in internal coordinates (parameters.h); the
// Jacobian comes from finite differences whose forward runs execute in parallel (OpenMP,
// Options::num_threads); residuals are noise-normalised per block; DIC blocks get a robust
// loss. A failed trial run rejects that step; the budget, an interrupt or a failure end the
// fit with the best point so far, marked not converged.
#include <atomic>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "kolsky/calibrate/forward_model.h"
#include "kolsky/calibrate/measurements.h"
#include "kolsky/calibrate/parameters.h"

namespace kolsky::calibrate {

enum class RobustLoss { none, huber, cauchy };

struct Options {
  int max_simulations = 200;  // budget in forward runs (the base run counts)
  int max_iterations = 50;
  int num_threads = 1;  // concurrent forward runs
  bool central_differences = true;
  double function_tolerance = 1e-8;
  double parameter_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  RobustLoss gauge_loss = RobustLoss::none;
  RobustLoss dic_loss = RobustLoss::huber;
  double loss_scale = 3.0;  // in noise standard deviations
  // Each block is weighted so that its expected share of the cost is the same whatever its
  // sample count (docs/calibration.md); false: plain maximum likelihood.
  bool balance_blocks = true;
  // Threshold scan before the Ceres fit (docs/calibration.md "Strength fits from above"): each free
  // parameter with a scan_step (the breaking thresholds tensile_strength and tau0), in turn, is
  // evaluated at threshold_scan_points steps of scan_step on either side of the current point
  // (one parallel batch per parameter), and the fit starts from the lowest cost found. The
  // response to a breaking threshold is a staircase whose misfit is one-sided: a model
  // stronger than the specimen misses only the late collapse, so from above the
  // finite-difference slope is weak or zero and Ceres stalls. 0: no scan. Skipped when the
  // budget would not leave room for the scan plus one Jacobian.
  int threshold_scan_points = 3;
  // Staged fit: elastic and placement parameters first on data before pre_fracture_end_s
  // (or the start run's first fracture time), then every free parameter on all data.
  bool staged = false;
  double pre_fracture_end_s = 0.0;  // <= 0: from the start run
  // Identifiability: a direction of the scaled Jacobian with singular value below
  // min_relative_singular_value * s_max, or standard deviation above max_identifiable_sd
  // (internal units), is not determined by the data.
  double min_relative_singular_value = 1e-6;
  double max_identifiable_sd = 0.5;
  double component_threshold = 0.3;  // |component| naming a parameter in such a direction
  // Eq. (5) envelope check (docs/calibration.md, "What a shot can tell apart"): a, b and k act
  // only through tau_s(P) at the pressures where springs broke in shear. When two or more of
  // them are free, the matrix d tau_s(P_i) / d(a, b, k) (internal units, columns normalised)
  // over the shear breaks of the result's run is decomposed; a direction whose relative
  // singular value lies below envelope_min_relative_singular_value is not determined by the
  // shot, whatever the finite-difference Jacobian says (whose columns on a breaking staircase
  // carry roughness that looks like information). 1e-2 is reached when the breaks span about
  // 0.4 P_HEL (granite-like b, k); 0 switches the check off.
  double envelope_min_relative_singular_value = 1e-2;
  // Honest standard deviations (docs/calibration.md, "Model error"). The covariance is scaled
  // by the reduced chi-square when it exceeds 1 (never below: the noise levels are measured).
  // Each residual block is also cut into consistency_segments contiguous parts (in time for a
  // gauge, in frames for DIC); when the parts' separate estimates disagree beyond their noise
  // at the significance level consistency_p_value (a model error, or noise correlated in
  // time), the variance is raised to the information-weighted mean square of the parts'
  // deviations from the fit (docs/calibration.md).
  // consistency_segments = 1 switches the check off.
  int consistency_segments = 4;
  double consistency_p_value = 0.05;
  // Secant check of the derived envelope quantities (DerivedQuantity, docs/calibration.md):
  // for each determined quantity the cost is evaluated at the result moved by
  // +-derived_secant_check_sd and +-2 derived_secant_check_sd reported sd along the quantity's
  // least-cost direction (4 runs each, in one parallel batch, 12 reserved from max_simulations
  // when an Eq. 4 or 5 parameter is free). At each distance the rise of the cost, averaged over
  // both sides, is compared with the Gauss-Newton prediction; where the cost rises less (the
  // finite-difference Jacobian on a breaking staircase overstates the curvature), the sd is
  // multiplied by sqrt(predicted / actual), the larger of the two. It is never reduced. 0
  // switches the check off.
  double derived_secant_check_sd = 2.0;
  // Set from elsewhere (a SIGINT handler) to stop; checked between forward runs and at every
  // iteration.
  const std::atomic<bool>* interrupt = nullptr;

  bool validate(std::string* error) const;
};

enum class Termination {
  converged,         // Ceres met a tolerance
  iteration_limit,   // max_iterations reached
  budget_exhausted,  // the next Jacobian or step would exceed max_simulations
  interrupted,       // Options::interrupt was set
  invalid_start,     // start outside bounds, no free parameter, or the start run failed
  failed,            // Ceres or the forward model failed at an accepted point
};
const char* termination_name(Termination termination);

struct IterationRecord {
  int stage = 1;
  int iteration = 0;
  double cost = 0.0;           // 0.5 * sum of weighted squared residuals (after loss)
  std::vector<double> values;  // free parameters, SI, in Summary::free_names order
  int simulations = 0;         // used so far
  double wall_time_s = 0.0;
  bool step_accepted = true;
};

// A direction in internal coordinates that the data do not determine.
struct UnidentifiedDirection {
  double singular_value = 0.0;
  double sd_internal = 0.0;  // standard deviation along it (inf for a null direction)
  std::vector<std::pair<std::string, double>> components;  // parameters with large components
  std::string description;  // e.g. "0.71 ln(kn_factor) + 0.71 ln(youngs_modulus)"
};

// A quantity of the shear envelope that a shot can determine, derived from the free strength
// parameters (docs/calibration.md, "Shear envelope quantities a shot determines"): tau_s at the
// representative break pressure P*, the cohesion tau_s(0) and the initial slope d tau_s / dP
// at P = 0, for Eq. (4) (tau0 + alpha P) or Eq. (5) (tau_HEL (a + b exp(-k P / P_HEL))).
// The sd is the delta method, g^T Cov g with g the quantity's gradient, over the covariance
// restricted to the directions the shot determines (the Eq. 5 envelope's null directions
// projected out of the Jacobian), with the same noise and model-error scaling as the
// parameters' sd.
struct DerivedQuantity {
  std::string name;  // shear_strength_at_p_star, cohesion, initial_pressure_slope
  std::string unit;  // SI: Pa or 1
  double value = 0.0;
  double sd = 0.0;  // NaN when not determined
  // False when the quantity's gradient has a component along a direction the data do not
  // determine (above Options::component_threshold for a finite-difference direction, above
  // Options::envelope_min_relative_singular_value for an Eq. 5 envelope direction); then its
  // value is where the fit stopped, not a measurement.
  bool determined = false;
  // Largest component of the normalised gradient along an undetermined direction (0: none).
  double undetermined_component = 0.0;
  // Secant check (Options::derived_secant_check_sd): the larger of the Gauss-Newton cost rise
  // over the actual one at the two distances, and the factor the sd was multiplied by
  // (sqrt(max(1, ratio))); ratio NaN and factor 1 when not checked.
  double secant_curvature_ratio = NAN;
  double secant_scale = 1.0;
  std::string description;
};

struct Uncertainty {
  bool computed = false;
  std::string message;
  // sqrt of the reduced chi-square used to scale the covariance: max(1, reduced_chi_square).
  double residual_scale = 1.0;
  double reduced_chi_square = 1.0;  // sum rho' r^2 / (sum rho' - n), noise-normalised residuals
  // Segment consistency (Options::consistency_segments): chi-square of the segments' separate
  // estimates about the fit, in units of the residual noise, and its degrees of freedom; the
  // factor the standard deviations were multiplied by (1 when the disagreement is not
  // significant, or not tested).
  double consistency_chi_square = 0.0;
  int consistency_dof = 0;
  double consistency_threshold = 0.0;  // chi-square quantile at 1 - consistency_p_value
  double model_error_scale = 1.0;
  bool model_error_detected = false;
  std::vector<double> singular_values;  // of the scaled Jacobian, descending
  // Right singular vectors of the scaled Jacobian, internal coordinates: singular_vectors[i][k]
  // is component i (free parameter i) of the direction of singular_values[k]. The Jacobian is
  // the one the covariance uses, with the Eq. (5) envelope's null directions projected out.
  std::vector<std::vector<double>> singular_vectors;
  std::vector<double> sd;  // per free parameter, SI (NaN where not identifiable)
  std::vector<std::vector<double>> covariance;   // SI, free x free
  std::vector<std::vector<double>> correlation;  // free x free
  std::vector<bool> identifiable;                // per free parameter
  std::vector<UnidentifiedDirection> unidentified;
  // Shear envelope quantities (DerivedQuantity), when an Eq. (4) or Eq. (5) parameter is free
  // and the result's run reports its fracture record. P* is the median pressure of the run's
  // shear breaks (NaN when it has none; then only cohesion and slope are derived).
  double representative_shear_pressure_Pa = 0.0;
  int shear_breaks = 0;
  std::vector<DerivedQuantity> derived;
};

struct BlockReport {
  std::string name;
  int residuals = 0;
  double noise_sd = 0.0;   // value units
  double weight = 1.0;     // balancing weight
  double rms_start = 0.0;  // rms of noise-normalised residuals
  double rms_final = 0.0;
};

struct Summary {
  Termination termination = Termination::failed;
  std::string message;
  bool converged() const { return termination == Termination::converged; }
  std::vector<Parameter> start;       // as given
  std::vector<Parameter> parameters;  // best values
  std::vector<std::string> free_names;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int num_residuals = 0;
  int simulations = 0;
  int failed_simulations = 0;
  double wall_time_s = 0.0;
  std::vector<IterationRecord> iterations;
  std::vector<BlockReport> blocks;
  Uncertainty uncertainty;
};

// Called after every iteration (accepted or not), from the calling thread.
using ProgressCallback = std::function<void(const IterationRecord&)>;

Summary calibrate(const ForwardModel& model, const Measurements& measurements,
                  const std::vector<Parameter>& parameters, const Options& options,
                  const ProgressCallback& progress = {});

}  // namespace kolsky::calibrate
