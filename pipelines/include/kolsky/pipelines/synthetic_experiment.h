#pragma once
// `kolsky synth`: a synthetic experiment made from a CDEM simulation of a scenario: camera
// frames of the simulated specimen (synthetic_frames.h) as 16-bit TIFF files, and the two bar
// gauge records with noise, as CSV and in the case file. This is how later stages are tested
// without a laboratory, and how a lab checks that a planned test resolves what it should.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

struct SynthOptions {
  std::filesystem::path case_path;        // /setup and /experiment/synthetic are written here
  std::filesystem::path frames_dir;       // frame_NNNN.tif, frame_times.txt, gauges.csv
  std::filesystem::path truth_case_path;  // when set: the truth simulation's /simulation
  // The truth runs with fracture (as `kolsky simulate --fracture`): interfaces break by the
  // scenario's strengths and soften with its fracture energies, with broken-pair contact and,
  // with face_contact, node-to-face contact. The frames are rendered from every block's own
  // corners, so the truth's separated interfaces are gaps in the image; the truth case file
  // then holds /simulation/cracks and /simulation/springs (weight, open_time) as its crack
  // record (docs/case-file.md).
  bool fracture = false;
  bool face_contact = true;
  int frame_step = 1;  // render every frame_step-th camera frame
  int supersampling = 3;
  double gauge_noise_strain = 2e-6;   // Gaussian noise std on each gauge record
  double gauge_offset_strain = 5e-6;  // constant offset (a bridge never balances exactly)
  double pre_trigger_s = 50e-6;       // quiet record before the incident pulse reaches the gauge
  double speckle_sigma_px = 1.4;      // Gaussian spot size of the painted speckle
  std::uint64_t seed = 2026;
  int num_threads = 1;
  std::function<void(const std::string&)> progress;  // one line per phase, may be empty
  // Progress within a phase, may be empty: ("simulation", simulated time, end time, in s) about
  // every 200 solver steps, then ("frames", frames rendered, frames to render) after each frame.
  std::function<void(const std::string& phase, double done, double total)> phase_progress;
  // Ctrl-C (pipelines/progress.h): checked at every solver step and between frames. When set,
  // the summary comes back with interrupted = true and nothing is written to the case file; the
  // truth case file is written only by a simulation that finished, frames already rendered stay.
  const std::atomic<bool>* interrupt = nullptr;

  bool validate(std::string* error) const;
};

struct SynthSummary {
  // finished, or interrupted (then case_path was not written; see message).
  StageTermination termination = StageTermination::finished;
  int blocks = 0;
  int broken_semi_springs = 0;  // with fracture: broken by the end of the truth run
  int open_semi_springs = 0;    // with fracture: of those, fully open (weight 0) at the end
  int frames_written = 0;
  double simulated_time_s = 0.0;
  double time_step_s = 0.0;
  std::vector<std::filesystem::path> frame_files;
  std::filesystem::path gauges_csv;
  std::string message;
  bool interrupted = false;  // stopped by SynthOptions::interrupt; case_path not written
};

// Throws data::InputError for bad options and std::runtime_error when the simulation fails.
SynthSummary make_synthetic_experiment(const data::Scenario& scenario, const SynthOptions& options);

}  // namespace kolsky::pipelines
