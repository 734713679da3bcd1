#pragma once
// One material from several shots (docs/calibration.md, "Several shots"; issue 26). A lab fires
// the same rock at several loads or on several geometries and wants one set of constants that
// fits them all. Shared constants (the material's) act on every shot; per-shot nuisance
// parameters (time offset, placement, pixel scale, or any parameter named per shot) are fitted
// for each shot under the name NAME@SHOT ("time_offset@III-100"). Each shot keeps its own
// measured noise levels and its own residual blocks (named SHOT/reflected, SHOT/dic, ...), all
// balanced as in the single-shot fit; the forward runs of all shots needed at a point and its
// finite differences go in one parallel batch (Options::num_threads).
//
// Beyond the fit: the identifiability over the joint problem and with each shot left out or
// alone (singular values, sd, undetermined combinations, from the joint fit's runs), the
// pressure range the shots' shear breaks cover with tau_s at each shot's break pressure and the
// secant slope between consecutive ones (Eq. 4 or 5), and an experiment design that ranks
// candidate shots by the predicted sd of a chosen constant from the Jacobian of each simulated
// candidate at the current estimate.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "kolsky/calibrate/calibrator.h"

namespace kolsky::calibrate {

// "time_offset", "III-100" -> "time_offset@III-100".
std::string per_shot_name(const std::string& parameter, const std::string& shot);
// "time_offset@III-100" -> {"time_offset", "III-100"}; a shared name -> {name, ""}.
std::pair<std::string, std::string> split_per_shot_name(const std::string& name);

struct ShotInput {
  // Unique among the shots, not empty, without '@', ',' or '/': it names the shot's per-shot
  // parameters and residual blocks.
  std::string name;
  const ForwardModel* model = nullptr;  // the shot's own scenario (load, geometry); not owned
  Measurements measurements;            // gauges, DIC, or both: a shot is used for what it has
};

// A planned shot for the experiment design: its model, and the layout of what it would measure
// (gauge times and windows, DIC points and frames, and the noise levels expected). The values
// are replaced by the simulation at the current estimate.
struct DesignCandidate {
  std::string name;  // as ShotInput::name, and distinct from the shots'
  const ForwardModel* model = nullptr;
  Measurements layout;
};

struct MultiShotOptions {
  // As for one shot; max_simulations counts the runs of every shot (a point costs one run per
  // shot whose simulation it changes), num_threads spreads all of them.
  Options fit;
  // Parameters fitted per shot: each NAME here becomes NAME@SHOT for every shot, with NAME's
  // start, bounds, scale and step, and NAME itself leaves the shared list. Parameters already
  // named NAME@SHOT in the list given to calibrate_shots() are per-shot as they are.
  std::vector<std::string> per_shot;
  // Identifiability without each shot and with each shot alone, at the joint result, from the
  // joint fit's runs (no extra simulation when they are still cached).
  bool subsets = true;
  // Experiment design after the fit (empty: none): which candidate would most reduce the sd of
  // design_target (a free shared parameter, or a derived envelope quantity such as
  // shear_strength_at_p_star); each candidate costs one run plus two per free simulation
  // parameter, within max_simulations.
  std::vector<DesignCandidate> candidates;
  std::string design_target;
  // Runs the analyses after the fit may use beyond fit.max_simulations (the design's candidate
  // runs, and subset runs the fit's cache no longer holds).
  int analysis_simulations = 100;

  bool validate(std::string* error) const;
};

// Identifiability of a subset of the shots at the joint result (the joint covariance machinery
// over the subset's rows and the columns its shots see).
struct SubsetAnalysis {
  std::string label;               // "all shots", "without III-100", "only III-100"
  std::vector<std::string> shots;  // the shots in it
  bool computed = false;
  std::string message;
  std::vector<std::string> free_names;  // the free parameters its shots see
  std::vector<double> singular_values;  // of its scaled Jacobian, descending
  std::vector<double> sd;               // per free_names, SI (NaN where not identifiable)
  std::vector<UnidentifiedDirection> unidentified;
  std::vector<DerivedQuantity> derived;  // envelope quantities over its shots' breaks
};

// One shot at the joint result.
struct ShotFit {
  std::string name;
  std::vector<BlockReport> blocks;  // its residual blocks (names without the shot prefix)
  int tensile_breaks = 0, shear_breaks = 0;
  // Pressures (Eq. 6) of its shear breaks in the result's run: range and median (NaN: none).
  double shear_pressure_min_Pa = NAN, shear_pressure_max_Pa = NAN;
  double shear_pressure_median_Pa = NAN;
};

struct DesignRank {
  std::string candidate;
  bool ok = false;
  std::string message;     // why a candidate could not be assessed
  double target_sd = NAN;  // predicted sd of the target with this shot added (NaN: not determined)
  std::vector<std::string> free_names;   // the shared and per-shot parameters, candidate's too
  std::vector<double> sd;                // predicted sd of each, SI
  std::vector<DerivedQuantity> derived;  // predicted envelope quantities
  double pressure_min_Pa = NAN, pressure_max_Pa = NAN;  // of the candidate's shear breaks
};

struct DesignSummary {
  bool computed = false;
  std::string message;
  std::string target;
  double current_sd = NAN;          // of the target from the shots fitted (NaN: not determined)
  std::vector<DesignRank> ranking;  // lowest predicted target sd first; not assessable ones last
  int simulations = 0;
};

struct MultiShotSummary {
  Termination termination = Termination::failed;
  std::string message;
  bool converged() const { return termination == Termination::converged; }
  // The joint fit; parameter names NAME or NAME@SHOT, blocks SHOT/BLOCK, its uncertainty over
  // every shot (the derived quantities include shear_strength_at@SHOT per shot with shear breaks
  // and envelope_slope@SHOT1..SHOT2 between consecutive break pressures).
  Summary joint;
  std::vector<std::string> shot_names;
  std::vector<ShotFit> shots;
  // Shear breaks of every shot at the result: the pressure range the envelope is sampled over.
  double shear_pressure_min_Pa = NAN, shear_pressure_max_Pa = NAN;
  int shear_breaks = 0;
  std::vector<SubsetAnalysis> subsets;  // without each shot, then each shot alone
  DesignSummary design;
};

// The shared list with every MultiShotOptions::per_shot NAME replaced by NAME@SHOT for each shot
// (in shot order, after the shared ones). Throws data::InputError for a per-shot name not in
// the list.
std::vector<Parameter> expand_per_shot(const std::vector<Parameter>& parameters,
                                       const std::vector<std::string>& shot_names,
                                       const std::vector<std::string>& per_shot);

// Fits the shots jointly. `parameters` is the shared list (as for calibrate(); per-shot names
// expanded by expand_per_shot() here). Bad shots or options end as invalid_start with the
// reason, like calibrate(); Options::staged is not supported with several shots.
MultiShotSummary calibrate_shots(const std::vector<ShotInput>& shots,
                                 const std::vector<Parameter>& parameters,
                                 const MultiShotOptions& options,
                                 const ProgressCallback& progress = {});

}  // namespace kolsky::calibrate
