// kolsky: the command-line entry point. Subcommands register in commands.h.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Kolsky: split Hopkinson pressure bar analysis, DIC, CDEM simulation and calibration "
      "for brittle specimens."};
  app.set_version_flag("--version", std::string("kolsky ") + KOLSKY_VERSION);
  app.require_subcommand(1);
  // A case-file writer that waits for another's lock, or removes a stale temporary, says so.
  kolsky::data::default_case_write_options().notice = [](const std::string& line) {
    std::cerr << "kolsky: " << line << std::endl;
  };
  kolsky::pipelines::add_scenario_command(app);
  // Subcommand registrations, one per line below this marker.
  // [register]
  kolsky::pipelines::add_dic_command(app);
  kolsky::pipelines::add_roi_command(app);
  kolsky::pipelines::add_frames_command(app);
  kolsky::pipelines::add_calibrate_command(app);
  kolsky::pipelines::add_pulses_command(app);
  kolsky::pipelines::add_mesh_command(app);
  kolsky::pipelines::add_simulate_command(app);
  kolsky::pipelines::add_synth_command(app);
  kolsky::pipelines::add_compare_cracks_command(app);
  kolsky::pipelines::add_report_command(app);
  kolsky::pipelines::add_demo_command(app);
  kolsky::pipelines::add_study_command(app);
  kolsky::pipelines::add_tradeoff_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other parse error is bad input (conventions.md: 2).
    const int cli_status = app.exit(e);
    return cli_status == 0 ? 0 : 2;
  } catch (const kolsky::data::InputError& e) {
    std::cerr << "kolsky: error: " << e.what() << "\n";
    return 2;
  } catch (const kolsky::data::CaseFileError& e) {
    std::cerr << "kolsky: error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "kolsky: error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "kolsky: error: an unexpected failure (a library error of unknown type)\n";
    return 1;
  }
  return 0;
}
