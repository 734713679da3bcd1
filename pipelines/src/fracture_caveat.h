#pragma once
// What a fracture run of the springs mode must be told: with a mode that has no fracture energy
// (brittle breaking) its crack tips outrun the Rayleigh wave, a check of issue 5 that the
// shared-nodes mode passes brittle and both modes pass with fracture energies
// (docs/fracture.md "Crack-tip speed"; tests Softening.DISABLED_BrittleSprings*,
// Softening.SpringsWithAFractureEnergy*, Softening.SharedNodes*).
#include <optional>
#include <string>

#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

// A note for a fracture run of scenario `s` (after overrides), or none when its intact
// interfaces are shared nodes or its material gives both fracture energies. Not noted: a
// fracture energy so small that the springs' law is brittle anyway (2 G / f <= f / k, fracture.h
// SofteningLaw::brittle; for mode I below f_t^2 h / (2 P M), about 0.02 J/m^2 for the study's
// granite at 1 mm), which depends on the mesh.
inline std::optional<std::string> springs_fracture_caveat(const data::Scenario& s) {
  if (s.intact_interfaces != data::IntactInterfaces::springs) return std::nullopt;
  const bool has_I = s.material.fracture_energy_I_J_m2.has_value();
  const bool has_II = s.material.fracture_energy_II_J_m2.has_value();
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
         " brittle: brittle crack tips in this mode run faster than the Rayleigh wave (3.8 km/s "
         "against 2.14 km/s measured); give both fracture energies or use intact_interfaces = "
         "\"shared_nodes\" (docs/fracture.md)";
}

}  // namespace kolsky::pipelines
