#pragma once
// The discontinuity pass (internal; issue 22, docs/dic.md "Cracks").
#include <vector>

#include "icgn.h"
#include "kolsky/dic/correlate.h"

namespace kolsky::dic::detail {

struct DiscontinuityPass {
  std::vector<CrackSite> sites;
  double median_residual_grey = 0.0;
  int candidates = 0;   // points examined (straddling suspects and failed points)
  int split = 0;        // valid after a split
  int recovered = 0;    // failed in propagation, valid now (split or whole)
  int invalidated = 0;  // valid in propagation, `discontinuity` now
};

// Runs over the propagated `field` of `grid` (against `ref` and `deformed`) and rewrites the
// points it examines: a straddling subset is split along the crack and refitted on its
// centre's side, or set to `discontinuity`; a point that failed is refitted from its clean
// neighbours when they allow it. Points whose residual is at the frame's noise level are read,
// never changed. The result does not depend on o.num_threads.
DiscontinuityPass resolve_discontinuities(const ReferenceData& ref, const BSplineImage& deformed,
                                          const Grid& grid, const Options& o, Field& field);

}  // namespace kolsky::dic::detail
