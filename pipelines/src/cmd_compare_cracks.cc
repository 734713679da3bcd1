// `kolsky compare-cracks CASE.h5 [--simulation SIM.h5]`: the cracks DIC measured (/dic/cracks of
// CASE.h5) against the open cracks of a simulation (/simulation of SIM.h5, default CASE.h5),
// issue 22 point 4 (crack_comparison.h). Writes /comparison/cracks into CASE.h5 and prints the
// table; the exit status is 0 whether or not the cracks agree (the verdict is data: the
// attribute `agree` and the printed line).
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/crack_comparison.h"
#include "output_checks.h"

namespace kolsky::pipelines {

void add_compare_cracks_command(CLI::App& app) {
  struct Args {
    std::string case_file, simulation;
    double min_length_mm = 0.0, match_distance_mm = 2.0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "compare-cracks",
      "Compare the cracks DIC measured (/dic/cracks) with a simulation's open cracks: paths, "
      "initiation, opening profiles; writes /comparison/cracks");
  cmd->add_option("CASE", a->case_file, "Case file with /dic/cracks (and /setup)")->required();
  cmd->add_option("--simulation", a->simulation,
                  "Case file with the simulation run with fracture (default: CASE), e.g. the "
                  "truth of kolsky synth --fracture --truth");
  cmd->add_option(
      "--min-length-mm", a->min_length_mm,
      "Shortest simulated open crack (default: two element sizes, as the study counts)");
  cmd->add_option("--match-distance-mm", a->match_distance_mm,
                  "Largest mean distance of a DIC crack to the simulated crack it is matched to")
      ->capture_default_str();
  cmd->callback([a] {
    // The flags are checked before a case file is opened, each named.
    check_finite_flag(a->min_length_mm, "--min-length-mm");
    check_finite_flag(a->match_distance_mm, "--match-distance-mm");
    if (a->min_length_mm < 0.0)
      throw data::InputError("", 0, "--min-length-mm",
                             "must not be negative (0: two element sizes)");
    if (!(a->match_distance_mm > 0.0))
      throw data::InputError("", 0, "--match-distance-mm", "must be positive");
    CrackComparisonOptions o;
    o.min_length_m = a->min_length_mm * 1e-3;
    o.match_distance_m = a->match_distance_mm * 1e-3;
    CrackComparison c;
    {
      const data::CaseReader dic_case(a->case_file);
      if (a->simulation.empty() || a->simulation == a->case_file) {
        c = compare_cracks(dic_case, dic_case, o);
      } else {
        const data::CaseReader sim_case(a->simulation);
        c = compare_cracks(dic_case, sim_case, o);
      }
    }
    write_crack_comparison(a->case_file, c, o);
    std::cout << "compare-cracks: " << c.simulated.size() << " simulated open crack(s) (at least "
              << c.min_length_m * 1e3 << " mm) against " << c.pairs.size() + c.unmatched_dic.size()
              << " DIC crack(s): " << c.pairs.size() << " matched\n";
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "  dic sim frame  dic->sim mean/max (mm)  sim->dic mean/max (mm)  initiation "
                 "dic/sim (us)  frames  opening error max (px)\n";
    for (const CrackPair& p : c.pairs) {
      std::cout << "  " << std::setw(3) << p.dic_crack << " " << std::setw(3) << p.sim_crack << " "
                << std::setw(5) << p.frame << "  " << p.dic_to_sim_mean_m * 1e3 << " / "
                << p.dic_to_sim_max_m * 1e3 << "           " << p.sim_to_dic_mean_m * 1e3 << " / "
                << p.sim_to_dic_max_m * 1e3 << "           " << p.dic_initiation_s * 1e6 << " / "
                << p.sim_initiation_s * 1e6 << "   " << p.dic_initiation_frame << "/"
                << p.sim_first_frame << "   " << p.max_opening_error_px << " (" << p.profile.size()
                << " vertices)\n";
    }
    for (const UnmatchedDicCrack& u : c.unmatched_dic) {
      std::cout << "  DIC crack " << u.id << " (frame " << u.frame << ") "
                << (u.at_boundary ? "along a flaw or the outline, not compared"
                                  : "unmatched: nearest simulated crack " +
                                        std::to_string(u.nearest_mean_m * 1e3) + " mm on average")
                << "\n";
    }
    for (const int id : c.unmatched_sim) {
      const SimulatedCrack& s = c.simulated[static_cast<std::size_t>(id - 1)];
      std::cout << "  simulated crack " << id << " unmatched: " << s.length_m * 1e3
                << " mm, formed at " << s.formed_s * 1e6 << " us, opening up to "
                << s.max_opening_px << " px at the last frame\n";
    }
    std::cout << "compare-cracks: " << (c.agree ? "agree: " : "disagree: ") << c.message << " -> "
              << a->case_file << " /comparison/cracks\n";
  });
}

}  // namespace kolsky::pipelines
