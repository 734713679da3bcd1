#pragma once
// What a fracture run of the springs mode must be told: two of issue 5's checks fail in it and
// pass in the shared-nodes mode (docs/fracture.md "Linear softening", "Crack-tip speed";
// tests Softening.DISABLED_* and Softening.SharedNodes*).
#include <optional>
#include <string>

#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

// A note for a fracture run of scenario `s` (after overrides), or none when its intact
// interfaces are shared nodes.
inline std::optional<std::string> springs_fracture_caveat(const data::Scenario& s) {
  if (s.intact_interfaces != data::IntactInterfaces::springs) return std::nullopt;
  std::string note =
      "note: fracture with intact_interfaces = \"springs\": in this mode crack tips run faster "
      "than the Rayleigh wave (3.8 km/s against 2.14 km/s measured)";
  if (s.material.fracture_energy_I_J_m2 || s.material.fracture_energy_II_J_m2) {
    note += " and a softening crack dissipates 9-14 % more than G times its area";
  }
  note += "; intact_interfaces = \"shared_nodes\" passes both checks (docs/fracture.md)";
  return note;
}

}  // namespace kolsky::pipelines
