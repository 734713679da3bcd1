#pragma once
// Internal: the residual vector of a calibration and its finite-difference Jacobian in
// internal coordinates, with a cache of forward runs (docs/calibration.md).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/calibrate/calibrator.h"

namespace ceres {
class LossFunction;
}

namespace kolsky::calibrate::detail {

struct BlockLayout {
  std::string name;
  int shot = 0;    // index into Problem's shots
  int offset = 0;  // first residual
  int count = 0;
  int group = 2;  // residuals per Ceres residual block (gauge: count, DIC: 2)
  double weight = 1.0;
  double noise_sd = 1.0;
  bool dic = false;
  const ceres::LossFunction* loss = nullptr;  // nullptr: squared loss
};

// Indices of compared samples.
struct GaugeRows {
  int series = 0;
  std::vector<int> samples;
};
struct DicRows {
  std::vector<int> frame, point;  // one entry per compared (frame, point)
};

// One shot of the problem: its forward model, its data, and which of the problem's parameters
// it sees under which name (a per-shot parameter "time_offset@III-100" is its "time_offset").
// The single-shot problem has one shot that sees every parameter under its own name.
struct ShotData {
  std::string name;  // "" for the single-shot problem; prefixes its block names otherwise
  const ForwardModel* model = nullptr;
  const Measurements* data = nullptr;
  std::vector<int> parameters;           // indices into the problem's parameters
  std::vector<std::string> local_names;  // the name each has for this shot's model and data
};
// Every parameter under its own name (the single-shot problem).
ShotData whole_problem_shot(const ForwardModel& model, const Measurements& data,
                            const std::vector<Parameter>& parameters);

class Problem {
 public:
  // Residuals compare data at simulation times <= max_time_s (infinity: all). `parameters`
  // holds every parameter; the free ones are the unknowns, in order.
  Problem(const ForwardModel& model, const Measurements& measurements,
          std::vector<Parameter> parameters, const Options& options, double max_time_s,
          int simulation_budget, const ceres::LossFunction* gauge_loss,
          const ceres::LossFunction* dic_loss);
  // Several shots sharing the parameters (docs/calibration.md, "Several shots"): the residual
  // vector is the shots' blocks in shot order; a forward run is one shot at its simulation
  // parameters, and the runs of all shots needed at a point (and its finite differences) go in
  // one parallel batch. A free parameter a shot does not see has a zero column in its rows.
  Problem(std::vector<ShotData> shots, std::vector<Parameter> parameters, const Options& options,
          double max_time_s, int simulation_budget, const ceres::LossFunction* gauge_loss,
          const ceres::LossFunction* dic_loss);

  int num_shots() const { return static_cast<int>(shots_.size()); }
  const std::vector<ShotData>& shots() const { return shots_; }
  // Shot `s`'s parameters under its local names (values from `p`, the problem's parameters).
  std::vector<Parameter> local_parameters(int s, const std::vector<Parameter>& p) const;
  // The cached runs of another problem over the same shots (matched by name and parameter
  // values), so that evaluations here at points it ran cost nothing.
  void adopt_runs(const Problem& other);
  int num_free() const { return static_cast<int>(free_.size()); }
  int num_residuals() const { return num_residuals_; }
  const std::vector<BlockLayout>& blocks() const { return blocks_; }
  const std::vector<Parameter>& parameters() const { return parameters_; }
  const std::vector<int>& free_indices() const { return free_; }

  std::vector<double> start_internal() const;
  // Parameters with the free ones set from internal coordinates z.
  std::vector<Parameter> parameters_at(const double* z) const;

  // Residuals (weighted, noise-normalised) at z, and the Jacobian (d r / d z) if asked.
  // Returns false when a needed forward run failed, the budget would be exceeded or an
  // interrupt is set; error() says which.
  bool evaluate(const double* z, bool jacobian);
  // Runs the forward models of every point in `points` (internal coordinates) not yet cached,
  // in one parallel batch, so that evaluate() at them costs nothing more. False on budget or
  // interrupt (as evaluate).
  bool prefetch(const std::vector<std::vector<double>>& points);
  int budget() const { return budget_; }
  // Raises the budget by `runs` (the calibrator's reserve for the secant check of derived
  // quantities, Options::derived_secant_check) and clears the budget-hit flag.
  void add_budget(int runs) {
    budget_ += runs;
    budget_hit_ = false;
  }
  // The simulated shot of the forward run at z if it is cached and succeeded, else nullptr
  // (the first shot's, for several).
  const SimulatedShot* shot_at(const double* z) const;
  const SimulatedShot* shot_at(int s, const double* z) const;
  // The fracture record at z: the single shot's, or for several the shots' merged (breaks
  // summed, the shear pressures of all, first times the earliest, the envelope scales of the
  // first shot that has them). nullopt when a run at z is not cached or reports no record.
  std::optional<FractureRecord> fracture_record_at(const double* z) const;
  // True when every shot's run at z is cached and succeeded.
  bool runs_cached_at(const double* z) const;
  const Eigen::VectorXd& residuals() const { return r_; }
  const Eigen::MatrixXd& jacobian() const { return j_; }
  // 0.5 * sum over residual blocks of loss(|block|^2).
  double cost(const Eigen::VectorXd& r) const;
  // Residuals of the start point divided by their block weight (for BlockReport).
  Eigen::VectorXd unweighted(const Eigen::VectorXd& r) const;

  // The last point whose Jacobian was computed (empty if none); restores its residuals.
  std::vector<double> restore_jacobian_point();
  const std::string& error() const { return error_; }
  int simulations() const { return simulations_; }
  int failed_simulations() const { return failed_; }
  bool budget_hit() const { return budget_hit_; }
  bool interrupted() const { return interrupted_; }
  // Best point evaluated so far (lowest cost).
  const std::vector<double>& best_z() const { return best_z_; }
  double best_cost() const { return best_cost_; }
  bool has_best() const { return !best_z_.empty(); }

 private:
  // A forward run: the shot's name and its simulation parameter values in its key order.
  using Key = std::pair<std::string, std::vector<double>>;
  Key key_of(int s, const std::vector<Parameter>& p) const;
  ParameterValues values_of_key(int s, const Key& key) const;
  int shot_of(const Key& key) const;
  // Runs every key not yet cached, in parallel. False on budget or interrupt.
  bool run_all(const std::vector<Key>& keys);
  // Residuals of shot s's rows for its run and the comparison parameters of `p` (the
  // problem's parameters); false if not finite.
  bool residuals_for(int s, const SimulatedShot& shot, const std::vector<Parameter>& p,
                     Eigen::VectorXd* r) const;
  std::string name_prefix(int s) const;  // "shot NAME: ", "" for the single shot
  // Rows of shot s.
  int row_offset(int s) const { return row_offset_[s]; }
  int row_count(int s) const { return row_offset_[s + 1] - row_offset_[s]; }
  void mark_failed(const Key& key);  // a run whose values are not finite
  const ForwardResult& cached(const Key& key) const { return cache_.at(key); }

  // Per shot: what it compares and how its parameters map.
  struct ShotRows {
    std::vector<int> sim_params;         // problem indices of its simulation parameters, key order
    std::vector<std::string> sim_names;  // their local names
    std::vector<GaugeRows> gauge_rows;
    std::vector<int> gauge_blocks;  // block index of each gauge_rows entry
    DicRows dic_rows;
    int dic_block = -1;
  };
  void add_shot_blocks(int s, double max_time_s, const ceres::LossFunction* gauge_loss,
                       const ceres::LossFunction* dic_loss);

  std::vector<ShotData> shots_;
  std::vector<ShotRows> rows_;
  std::vector<int> row_offset_;  // first row of each shot, and the total at the end
  std::vector<Parameter> parameters_;
  Options options_;
  std::vector<int> free_;
  std::vector<BlockLayout> blocks_;
  int num_residuals_ = 0;
  int budget_ = 0;

  std::map<Key, ForwardResult> cache_;
  std::vector<double> z_r_, z_j_;  // where r_ and j_ were evaluated
  std::vector<Key> j_keys_;        // the runs of the last Jacobian
  Eigen::VectorXd r_, r_j_;
  Eigen::MatrixXd j_;
  std::string error_;
  int simulations_ = 0;
  int failed_ = 0;
  bool budget_hit_ = false;
  bool interrupted_ = false;
  std::vector<double> best_z_;
  double best_cost_ = 0.0;
};

// Placement of DIC data: the reference image point (x_px, y_px) sits at the specimen-frame
// point x = offset_x + (x_px - cx) * p, y = offset_y - (y_px - cy) * p, p = pixel size *
// pixel_scale (image y runs downward). Displacements map with the same p and sign flip.
// The simulated value of `series` at face time t as `kolsky pulses` measures it: the face wave
// plus, for incident-bar series, the other wave's tail (GaugeSeries::incident_overlap_s).
double as_measured(const SimulatedShot& shot, const GaugeSeries& series, double t);

struct Placement {
  double offset_x = 0.0, offset_y = 0.0, pixel_m = 1e-4, time_offset = 0.0;
};
Placement placement_of(const std::vector<Parameter>& p, const DicSeries& dic);

}  // namespace kolsky::calibrate::detail
