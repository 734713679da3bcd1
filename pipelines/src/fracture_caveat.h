#pragma once
// What a fracture run of the springs mode must be told (docs/fracture.md "Crack-tip speed"):
// - breaking by each semi-spring's own traction (mesh.breaking_traction = "spring_force", the
//   default) with a mode that has no fracture energy: its brittle crack tips outrun the Rayleigh
//   wave (test Softening.DISABLED_BrittleSprings*), where breaking by the blocks' traction, the
//   shared-nodes mode, and fracture energies keep them below (Softening.BrittleSpringsByBlock*,
//   Softening.SharedNodes*, Softening.SpringsWithAFractureEnergy*);
// - breaking by the blocks' traction ("block_stress") with a fracture energy: the strip's crack
//   dissipated 14 % more than G A at 1 mm, where the check allows 10 % and the spring
//   traction gives 0.3 % (Softening.CrackAcrossAStrip*, docs/fracture.md).
#include <optional>
#include <string>

#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

// A note for a fracture run of scenario `s` (after overrides), or none when its intact
// interfaces are shared nodes, or it breaks by the spring traction with both fracture energies,
// or by the blocks' traction with neither. Not noted: a fracture energy so small that the
// springs' law is brittle anyway (2 G / f <= f / k, fracture.h SofteningLaw::brittle; for mode I
// below f_t^2 h / (2 P M), about 0.02 J/m^2 for the study's granite at 1 mm), which depends on
// the mesh.
inline std::optional<std::string> springs_fracture_caveat(const data::Scenario& s) {
  if (s.intact_interfaces != data::IntactInterfaces::springs) return std::nullopt;
  const bool has_I = s.material.fracture_energy_I_J_m2.has_value();
  const bool has_II = s.material.fracture_energy_II_J_m2.has_value();
  if (s.breaking_traction == data::BreakingTraction::block_stress) {
    if (!has_I && !has_II) return std::nullopt;
    return std::string(
        "note: fracture with intact_interfaces = \"springs\", mesh.breaking_traction = "
        "\"block_stress\" and a material.fracture_energy_*: softening started by the blocks' "
        "traction dissipated 14 % more than G A across a strip at 1 mm (0.3 % with "
        "\"spring_force\"); give the fracture energies with breaking_traction = \"spring_force\", "
        "or leave them out for brittle breaking (docs/fracture.md)");
  }
  if (has_I && has_II) return std::nullopt;
  const std::string missing = !has_I && !has_II
                                  ? "material.fracture_energy_I_J_m2 and "
                                    "material.fracture_energy_II_J_m2 are not given, so both "
                                    "modes break"
                              : !has_I ? "material.fracture_energy_I_J_m2 is not given, so mode I "
                                         "(tension) breaks"
                                       : "material.fracture_energy_II_J_m2 is not given, so mode "
                                         "II (shear) breaks";
  return "note: fracture with intact_interfaces = \"springs\" and " + missing +
         " brittle: brittle crack tips breaking by the springs' own traction run faster than the "
         "Rayleigh wave (3.8 km/s against 2.14 km/s measured); set mesh.breaking_traction = "
         "\"block_stress\" (2.1 km/s), give both fracture energies, or use intact_interfaces = "
         "\"shared_nodes\" (docs/fracture.md)";
}

}  // namespace kolsky::pipelines
