#include "kolsky/pipelines/synthetic_experiment.h"

#include <cmath>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/synthetic_frames.h"
#include "kolsky/run/scenario_run.h"
#include "kolsky/solver/case_output.h"

namespace kolsky::pipelines {
namespace {

std::string frame_file_name(int frame) {
  std::ostringstream name;
  name << "frame_" << std::setw(4) << std::setfill('0') << frame << ".tif";
  return name.str();
}

}  // namespace

bool SynthOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (case_path.empty()) return fail("the case file (--out) is required");
  if (frames_dir.empty()) return fail("the frames folder (--frames) is required");
  if (frame_step < 1) return fail("--frame-step must be at least 1");
  if (supersampling < 1 || supersampling > 8) return fail("--supersampling must lie in [1, 8]");
  if (!(gauge_noise_strain >= 0.0)) return fail("--gauge-noise-microstrain must not be negative");
  if (!(pre_trigger_s >= 0.0)) return fail("--pre-trigger-us must not be negative");
  if (!(speckle_sigma_px > 0.3)) return fail("--speckle-sigma-px must exceed 0.3");
  if (num_threads < 1) return fail("--threads must be at least 1");
  return true;
}

SynthSummary make_synthetic_experiment(const data::Scenario& scenario, const SynthOptions& o) {
  std::string error;
  if (!o.validate(&error)) throw data::InputError(error);
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  std::filesystem::create_directories(o.frames_dir);

  // The truth: a CDEM run with output at the rendered camera frames.
  const run::PreparedRun prepared = run::prepare_run(scenario);
  const solver::Mesh& mesh = prepared.mesh;
  const solver::Model& model = prepared.model;
  run::RunOptions truth_run;
  std::vector<int> frame_index;
  std::vector<double> frame_times_s;
  for (int k = 0; k < scenario.camera.frame_count; k += o.frame_step) {
    const double t = scenario.camera.frame_time_s(k);
    if (t < 0.0 || t > scenario.output.end_time_s) continue;
    frame_index.push_back(k);
    frame_times_s.push_back(t);
  }
  truth_run.output_times_s = frame_times_s;
  truth_run.num_threads = o.num_threads;
  truth_run.interrupt = o.interrupt;
  // As `kolsky simulate --fracture`: breaking by the scenario's strengths, softening with its
  // fracture energies, broken-pair and (unless told not to) face contact.
  truth_run.fracture = o.fracture;
  truth_run.face_contact = o.face_contact;
  if (o.phase_progress) {
    truth_run.progress_interval_steps = 200;
    truth_run.progress = [&](double t, double end) { o.phase_progress("simulation", t, end); };
  }
  say("simulating " + std::to_string(model.num_blocks) + " blocks");
  const solver::SimulationResult result = run::simulate_scenario(scenario, model, truth_run);
  SynthSummary summary;
  if (result.termination == solver::Termination::interrupted) {
    summary.interrupted = true;
    summary.termination = StageTermination::interrupted;
    summary.message =
        "the truth simulation was interrupted (" + result.message + "); nothing was written";
    return summary;
  }
  if (!result.ok()) throw std::runtime_error("the truth simulation failed: " + result.message);
  if (!o.truth_case_path.empty()) {
    data::CaseTransaction truth(o.truth_case_path);  // /setup with /simulation
    data::write_setup(truth, scenario);
    solver::write_simulation_case(truth, mesh, model, result);
    truth.commit();
    solver::write_simulation_xdmf(o.truth_case_path, model, result);
  }

  if (o.fracture) {
    summary.broken_semi_springs = static_cast<int>(result.cracks.size());
    for (const float w : result.spring_weight) summary.open_semi_springs += w > 0.0f ? 0 : 1;
  }

  // Frames: the speckle painted on the reference configuration, in image pixels. Each block is
  // drawn from its own three node copies (Frame::ux, uy hold one displacement per copy), so a
  // crack is exactly the blocks' separation. In the springs mode every block owns its copies;
  // in the shared-nodes mode the copies joined by intact interfaces form one group and move
  // bit-identically (docs/solver.md "Shared nodes"), and a broken edge splits the groups at its
  // vertices, so what shows as a gap is the separation the solver computed, no more: an edge
  // that broke alone inside intact material (its vertices still joined around the ring) shows
  // none, a cohesive (softening) interface shows its opening while it still carries traction.
  const auto& cam = scenario.camera;
  dic::SpeckleOptions speckle;
  speckle.x_min_px = -32;
  speckle.y_min_px = -32;
  speckle.x_max_px = cam.width_px + 32;
  speckle.y_max_px = cam.height_px + 32;
  speckle.spot_sigma_px = o.speckle_sigma_px;
  speckle.seed = o.seed;
  const dic::SpecklePattern pattern(speckle);
  auto to_px = [&](double x, double y, double* px, double* py) {
    *px = cam.specimen_centre_px.x + x / cam.pixel_size_m;
    *py = cam.specimen_centre_px.y - y / cam.pixel_size_m;
  };
  BodyImageOptions image_options;
  image_options.width_px = cam.width_px;
  image_options.height_px = cam.height_px;
  image_options.supersampling = o.supersampling;
  image_options.noise_std = cam.noise_fraction;
  image_options.bit_depth = cam.bit_depth;
  image_options.num_threads = o.num_threads;
  summary.blocks = model.num_blocks;
  summary.simulated_time_s = result.end_time_s;
  summary.time_step_s = result.time_step_s;
  // One time per rendered frame, in file order (the format `kolsky dic --frame-times` reads).
  // Written whole after the last frame, or after the frames done when interrupted.
  std::ostringstream times;
  times << "time_s\n" << std::setprecision(12);
  const auto write_times = [&] {
    data::write_file_atomically(o.frames_dir / "frame_times.txt", times.str());
  };
  for (std::size_t f = 0; f < result.frames.size(); ++f) {
    if (o.interrupt && o.interrupt->load()) {
      summary.interrupted = true;
      summary.termination = StageTermination::interrupted;
      summary.message =
          "interrupted after " + std::to_string(f) + " of " + std::to_string(result.frames.size()) +
          " frames; " + o.case_path.string() + " was not written" +
          (o.truth_case_path.empty() ? std::string()
                                     : ", the truth " + o.truth_case_path.string() + " was");
      summary.frames_written = static_cast<int>(f);
      write_times();
      return summary;
    }
    const auto& frame = result.frames[f];
    BlockCorners corners;
    corners.reference_px.resize(static_cast<std::size_t>(model.num_blocks));
    corners.current_px.resize(static_cast<std::size_t>(model.num_blocks));
    for (int b = 0; b < model.num_blocks; ++b) {
      for (int n = 0; n < 3; ++n) {
        const auto i = static_cast<std::size_t>(3 * b + n);
        auto& ref = corners.reference_px[static_cast<std::size_t>(b)];
        auto& cur = corners.current_px[static_cast<std::size_t>(b)];
        to_px(model.x0[i], model.y0[i], &ref[2 * n], &ref[2 * n + 1]);
        to_px(model.x0[i] + frame.ux[i], model.y0[i] + frame.uy[i], &cur[2 * n], &cur[2 * n + 1]);
      }
    }
    image_options.noise_seed = o.seed + 1000 + static_cast<std::uint64_t>(frame_index[f]);
    const cv::Mat image = render_body_image(pattern, corners, image_options);
    const auto path = o.frames_dir / frame_file_name(frame_index[f]);
    std::vector<unsigned char> encoded;
    if (!cv::imencode(path.extension().string(), image, encoded)) {
      throw data::OutputError("cannot encode frame " + path.string());
    }
    data::write_file_atomically(path, std::string(encoded.begin(), encoded.end()));
    summary.frame_files.push_back(path);
    times << cam.frame_time_s(frame_index[f]) << "\n";
    if (o.phase_progress) {
      o.phase_progress("frames", static_cast<double>(f + 1),
                       static_cast<double>(result.frames.size()));
    }
  }
  summary.frames_written = static_cast<int>(result.frames.size());
  write_times();

  // Gauges in the gauge's own sense (tension positive), with a quiet pre-trigger record,
  // an offset and Gaussian noise.
  const auto& g = result.gauges;
  const double dt =
      g.time_s.size() > 1 ? g.time_s[1] - g.time_s[0] : scenario.output.gauge_sample_interval_s;
  const int pre = static_cast<int>(std::round(o.pre_trigger_s / dt));
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> time, incident, transmitted;
  const double t0 = g.time_s.empty() ? 0.0 : g.time_s.front();
  for (int k = -pre; k < static_cast<int>(g.time_s.size()); ++k) {
    time.push_back(t0 + k * dt);
    const double gi = k < 0 ? 0.0 : -g.incident_gauge[static_cast<std::size_t>(k)];
    const double gt = k < 0 ? 0.0 : -g.transmitted_gauge[static_cast<std::size_t>(k)];
    incident.push_back(gi + o.gauge_offset_strain + o.gauge_noise_strain * noise(rng));
    transmitted.push_back(gt - o.gauge_offset_strain + o.gauge_noise_strain * noise(rng));
  }
  summary.gauges_csv = o.frames_dir / "gauges.csv";
  {
    std::ostringstream csv;
    csv << "time_s,incident_strain,transmitted_strain\n" << std::setprecision(10);
    for (std::size_t k = 0; k < time.size(); ++k) {
      csv << time[k] << "," << incident[k] << "," << transmitted[k] << "\n";
    }
    data::write_file_atomically(summary.gauges_csv, csv.str());
  }

  // /setup with /experiment/synthetic: one transaction.
  data::CaseTransaction transaction(o.case_path);
  data::write_setup(transaction, scenario);
  transaction.replace("/experiment/synthetic", [&](data::GroupWriter& w) {
    w.set_attribute("description",
                    std::string("synthetic experiment made by kolsky synth from a CDEM run"));
    w.set_attribute("seed", static_cast<std::int64_t>(o.seed));
    w.set_attribute("gauge_noise_strain", o.gauge_noise_strain);
    w.set_attribute("gauge_offset_strain", o.gauge_offset_strain);
    w.set_attribute("camera_noise_fraction", cam.noise_fraction);
    w.set_attribute("time_step_s", result.time_step_s);
    w.set_attribute("blocks", static_cast<std::int64_t>(model.num_blocks));
    w.write("gauge_time", time, "s");
    w.write("incident_gauge", incident, "1");
    w.write("transmitted_gauge", transmitted, "1");
    std::vector<std::int64_t> frames(frame_index.begin(), frame_index.end());
    w.write("frame_index", frames, "1");
    w.write("frame_time", frame_times_s, "s");
    std::vector<std::string> files;
    for (const auto& p : summary.frame_files) files.push_back(p.filename().string());
    w.write_strings("frame_file", files);
  });
  transaction.commit();
  std::ostringstream msg;
  msg << summary.frames_written << " frames and " << time.size() << " gauge samples from "
      << model.num_blocks << " blocks";
  if (o.fracture) {
    msg << "; the truth broke " << summary.broken_semi_springs << " of " << model.num_springs()
        << " semi-springs, " << summary.open_semi_springs << " fully open at the end";
  }
  summary.message = msg.str();
  return summary;
}

}  // namespace kolsky::pipelines
