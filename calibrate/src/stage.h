#pragma once
// Internal: one Ceres fit over a detail::Problem (threshold scan, trust region, uncertainty and
// the secant check at the result), shared by calibrate() and calibrate_shots()
// (docs/calibration.md).
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kolsky/calibrate/calibrator.h"
#include "problem.h"
#include "uncertainty.h"

namespace kolsky::calibrate::detail {

struct StageOutcome {
  Termination termination = Termination::failed;
  std::string message;
  std::vector<Parameter> parameters;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int simulations = 0;
  int failed = 0;
  Uncertainty uncertainty;
  std::vector<BlockReport> blocks;
  int num_residuals = 0;
};

struct StageHooks {
  // Extra envelope quantities for the uncertainty (several shots), from the problem at the
  // result; may be empty.
  std::function<EnvelopeExtras(const Problem& problem, const double* z_result)> envelope_at;
  // Called at the end with the problem (its run cache, and the residuals at the result), the
  // result z and the point where the uncertainty was computed (empty if none).
  std::function<void(Problem& problem, const std::vector<double>& z_result,
                     const std::vector<double>& z_uncertainty)>
      at_result;
};

// The start checks of calibrate(): names given once, finite values inside non-empty bounds,
// positive log-scale values, typical magnitudes and steps, at least one free parameter.
bool check_start(const std::vector<Parameter>& parameters, std::string* why);
// Ceres's loss for RobustLoss at `scale` (nullptr for none).
std::unique_ptr<ceres::LossFunction> make_loss(RobustLoss loss, double scale);

// Fits the free parameters over `shots` with at most `budget` runs; records iterations into
// `records` (stage number `stage`, simulation counts offset by sims_before).
StageOutcome run_stage(const std::vector<ShotData>& shots, const std::vector<Parameter>& parameters,
                       const Options& options, double max_time_s, int budget, int stage,
                       int sims_before, std::chrono::steady_clock::time_point t0,
                       const ProgressCallback& progress, std::vector<IterationRecord>* records,
                       const StageHooks& hooks = {});

}  // namespace kolsky::calibrate::detail
