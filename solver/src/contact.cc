#include "kolsky/solver/contact.h"

#include "contact_law.h"

namespace kolsky::solver {

ContactForce contact_force(const ContactLaw& law, double normal_gap_m, double slip_increment_m,
                           ContactPairState* state) {
  return detail::contact_force_inline(law, normal_gap_m, slip_increment_m, state);
}

}  // namespace kolsky::solver
