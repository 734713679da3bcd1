#pragma once
// The command-line choices of `kolsky simulate` and `kolsky study` that replace a scenario's
// [mesh] interface keys (docs/scenario-format.md): intact_interfaces, breaking_traction and
// block_kinematics. Each goes through data::override_scenario, so that /setup stores what is
// run and the scenario's own checks apply to it.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

struct InterfaceChoices {
  std::string intact_interfaces;  // empty: the scenario's
  std::string breaking_traction;  // empty: the scenario's
  std::string block_kinematics;   // empty: the scenario's

  // `whose` names the scenario in the help text ("the scenario's", "the scenarios'").
  void add_options(CLI::App* cmd, const std::string& whose) {
    cmd->add_option("--intact-interfaces", intact_interfaces,
                    "springs or shared_nodes, replacing " + whose +
                        " mesh.intact_interfaces (docs/solver.md \"Shared nodes\")")
        ->check(CLI::IsMember({"springs", "shared_nodes"}));
    cmd->add_option("--breaking-traction", breaking_traction,
                    "spring_force or block_stress, replacing " + whose +
                        " mesh.breaking_traction (springs mode; docs/fracture.md \"Crack-tip "
                        "speed\")")
        ->check(CLI::IsMember({"spring_force", "block_stress"}));
    cmd->add_option("--block-kinematics", block_kinematics,
                    "linear or corotational, replacing " + whose +
                        " mesh.block_kinematics (shared-nodes mode; docs/solver.md "
                        "\"Co-rotation\")")
        ->check(CLI::IsMember({"linear", "corotational"}));
  }

  void append_overrides(std::vector<data::ScenarioOverride>* overrides) const {
    if (!intact_interfaces.empty()) {
      overrides->push_back({"mesh.intact_interfaces", intact_interfaces});
    }
    if (!breaking_traction.empty()) {
      overrides->push_back({"mesh.breaking_traction", breaking_traction});
    }
    if (!block_kinematics.empty())
      overrides->push_back({"mesh.block_kinematics", block_kinematics});
  }
};

}  // namespace kolsky::pipelines
