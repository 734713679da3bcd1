#pragma once
// The one damage law of both interface modes (fracture.h SofteningLaw, docs/fracture.md
// "Linear softening"): the damage of one mode of a cracked interface for the largest separation
// reached, d = 1 - T / (k delta_max) on the softening branch T = f (delta_f - delta_max) /
// (delta_f - delta_0), 0 before the onset delta_0 = f / k, 1 past delta_f. A mode without
// fracture energy, or with too little (SofteningLaw::brittle), is brittle: 1 past the onset; a
// mode without strength breaks at any positive separation. The springs mode (fracture.cc)
// evaluates it at every step from the material; the crack interfaces of the shared-nodes mode
// (crack_interfaces.cc) keep it per semi-spring from the onset.
#include <cassert>
#include <cstdint>

#include "kolsky/solver/fracture.h"

namespace kolsky::solver::detail {

// Damage on the bilinear law between onset and full separation (0 < onset_m < full_m).
inline double bilinear_damage(double strength_Pa, double stiffness_Pa_m, double onset_m,
                              double full_m, double max_separation_m) {
  if (max_separation_m <= onset_m) return 0.0;
  if (max_separation_m >= full_m) return 1.0;
  assert(full_m > onset_m);
  const double traction = strength_Pa * (full_m - max_separation_m) / (full_m - onset_m);
  return 1.0 - traction / (stiffness_Pa_m * max_separation_m);
}

struct ModeLaw {
  enum Kind : std::uint8_t { no_strength, brittle, softening } kind = brittle;
  double strength_Pa = 0.0, stiffness_Pa_m = 0.0, onset_m = 0.0, full_m = 0.0;

  // `has_energy`: the material gives this mode's fracture energy (law.fracture_energy_J_m2).
  static ModeLaw of(const SofteningLaw& law, bool has_energy) {
    ModeLaw m;
    m.strength_Pa = law.strength_Pa;
    m.stiffness_Pa_m = law.stiffness_Pa_m;
    if (!(law.strength_Pa > 0.0)) {
      m.kind = no_strength;
      return m;
    }
    m.onset_m = law.onset_separation_m();
    m.full_m = law.full_separation_m();
    m.kind = !has_energy || law.brittle() ? brittle : softening;
    return m;
  }
  double damage(double max_separation_m) const {
    switch (kind) {
      case no_strength:
        return max_separation_m > 0.0 ? 1.0 : 0.0;
      case brittle:
        return max_separation_m > onset_m ? 1.0 : 0.0;
      case softening:
        break;
    }
    return bilinear_damage(strength_Pa, stiffness_Pa_m, onset_m, full_m, max_separation_m);
  }
};

}  // namespace kolsky::solver::detail
