#pragma once
// Subcommands of `kolsky`. Each lives in its own cmd_NAME.cc, adds itself to the app with
// add_NAME_command(), and reports failure by throwing (data::InputError, CaseFileError, or
// std::runtime_error); main() prints the message and exits non-zero.
#include <CLI/CLI.hpp>

namespace kolsky::pipelines {

void add_scenario_command(CLI::App& app);
// Subcommands: one declaration per line below this marker, in the order of `kolsky --help`.
// [commands]
void add_dic_command(CLI::App& app);
void add_roi_command(CLI::App& app);
void add_frames_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_pulses_command(CLI::App& app);
void add_mesh_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_compare_cracks_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_tradeoff_command(CLI::App& app);

}  // namespace kolsky::pipelines
