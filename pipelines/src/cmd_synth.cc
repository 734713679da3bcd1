// `kolsky synth S.toml --out CASE.h5 --frames DIR`: a synthetic experiment from a simulation.
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "fracture_caveat.h"
#include "interface_choices.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/synthetic_experiment.h"
#include "output_checks.h"
#include "threads_option.h"

namespace kolsky::pipelines {

void add_synth_command(CLI::App& app) {
  struct Args {
    std::string scenario, out, frames, truth;
    double element_size_mm = 0.0, end_time_us = 0.0, gauge_noise_microstrain = 2.0;
    bool no_face_contact = false;
    InterfaceChoices interfaces;  // [mesh] choices replaced from the command line
    SynthOptions options;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "synth",
      "Make a synthetic experiment from a CDEM simulation: camera frames (16-bit TIFF, speckle "
      "carried by the blocks, cracks open as gaps) and noisy gauge records (CSV and case file)");
  cmd->add_option("SCENARIO", a->scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--out", a->out, "Case file to write (/setup, /experiment/synthetic)")
      ->required();
  cmd->add_option("--frames", a->frames, "Folder for frame_NNNN.tif, frame_times.txt, gauges.csv")
      ->required();
  cmd->add_option("--truth", a->truth, "Also write the truth simulation to this case file");
  cmd->add_option("--element-size-mm", a->element_size_mm, "Override mesh.max_element_size_mm");
  cmd->add_option("--end-time-us", a->end_time_us, "Override output.end_time_us");
  cmd->add_option("--frame-step", a->options.frame_step, "Render every N-th camera frame")
      ->capture_default_str();
  cmd->add_option("--supersampling", a->options.supersampling,
                  "Sub-samples per pixel side for pixel integration")
      ->capture_default_str();
  cmd->add_option("--gauge-noise-microstrain", a->gauge_noise_microstrain,
                  "Gaussian noise on each gauge record")
      ->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "Seed of speckle and noise")->capture_default_str();
  add_threads_option(cmd, &a->options.num_threads, "Threads")->capture_default_str();
  cmd->add_flag("--fracture", a->options.fracture,
                "The truth breaks interfaces by the material's tensile and shear strength, "
                "softening with its fracture energies, with broken-pair and face contact (as "
                "kolsky simulate --fracture); its cracks are gaps in the frames and its crack "
                "record is in --truth");
  cmd->add_flag("--no-face-contact", a->no_face_contact,
                "With --fracture: contact of broken pairs only, no node-to-face contact");
  a->interfaces.add_options(cmd, "the scenario's");
  cmd->callback([a] {
    if (a->no_face_contact && !a->options.fracture) {
      throw data::InputError("", 0, "--no-face-contact", "applies only with --fracture");
    }
    a->options.face_contact = !a->no_face_contact;
    std::vector<data::ScenarioOverride> overrides;
    if (a->element_size_mm > 0.0)
      overrides.push_back({"mesh.max_element_size_mm", a->element_size_mm});
    if (a->end_time_us > 0.0) overrides.push_back({"output.end_time_us", a->end_time_us});
    a->interfaces.append_overrides(&overrides);
    check_finite_flag(a->element_size_mm, "--element-size-mm");
    check_finite_flag(a->end_time_us, "--end-time-us");
    data::Scenario s = data::load_scenario(a->scenario);
    if (!overrides.empty()) s = data::override_scenario(s, overrides);
    // Outputs checked before the truth run: none may name the scenario or another output.
    data::check_output_path(a->out, "--out");
    data::check_not_an_input(a->out, "--out", {{a->scenario, "the scenario"}});
    data::check_output_folder(a->frames, "--frames");
    if (!a->truth.empty()) {
      data::check_output_path(a->truth, "--truth");
      data::check_not_an_input(a->truth, "--truth", {{a->scenario, "the scenario"}});
      if (std::filesystem::absolute(a->truth) == std::filesystem::absolute(a->out)) {
        throw data::InputError("", 0, "--truth", "names the same file as --out");
      }
    }
    if (a->options.fracture) {
      if (const auto note = springs_fracture_caveat(s)) std::cerr << "synth: " << *note << "\n";
    }
    a->options.case_path = a->out;
    a->options.frames_dir = a->frames;
    a->options.truth_case_path = a->truth;
    a->options.gauge_noise_strain = a->gauge_noise_microstrain * 1e-6;
    a->options.progress = [](const std::string& line) { std::cerr << "synth: " << line << "\n"; };
    // One reporter per phase: simulated time, then frames rendered.
    std::unique_ptr<ProgressReporter> reporter;
    std::string phase;
    a->options.phase_progress = [&](const std::string& p, double done, double total) {
      if (p != phase) {
        if (reporter) reporter->finish(phase + " finished");
        phase = p;
        ProgressOptions po;
        po.stage = "synth: " + p;
        po.unit = p == "simulation" ? "us" : "frames";
        po.unit_scale = p == "simulation" ? 1e6 : 1.0;
        reporter = std::make_unique<ProgressReporter>(po);
      }
      reporter->update(done, total);
    };
    // Ctrl-C: the simulation stops at the next step, or the rendering before the next frame;
    // the case file is then not written (a partial synthetic experiment is not one), and the
    // exit status is 130.
    const InterruptGuard interrupt;
    a->options.interrupt = interrupt.flag();
    const SynthSummary summary = make_synthetic_experiment(s, a->options);
    if (reporter)
      reporter->finish(summary.interrupted ? phase + " interrupted" : phase + " finished");
    reporter.reset();
    if (summary.interrupted) exit_interrupted("synth: " + summary.message);
    std::cout << "synth: " << summary.message << "\n"
              << "synth: frames in " << a->frames << ", gauges in " << summary.gauges_csv.string()
              << ", case file " << a->out << "\n";
  });
}

}  // namespace kolsky::pipelines
