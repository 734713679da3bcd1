#pragma once
// Internal: covariance, correlation and identifiability at the end of a fit
// (docs/calibration.md, "Uncertainty").
#include "kolsky/calibrate/calibrator.h"
#include "problem.h"

namespace kolsky::calibrate::detail {

// Uses the residuals and Jacobian `problem` holds for the point z (evaluate(z, true) must
// have succeeded) and the parameters at z.
Uncertainty compute_uncertainty(const Problem& problem, const double* z, const Options& options);

}  // namespace kolsky::calibrate::detail
