#pragma once
// Internal: covariance, correlation and identifiability at the end of a fit
// (docs/calibration.md, "Uncertainty").
#include "kolsky/calibrate/calibrator.h"
#include "problem.h"

namespace kolsky::calibrate::detail {

// Uses the residuals and Jacobian `problem` holds for the point z (evaluate(z, true) must
// have succeeded) and the parameters at z.
// `derived_steps`, if given, receives for each entry of Uncertainty::derived the move in
// internal coordinates that changes that quantity by one reported sd at the least cost
// (Cov g / sqrt(g^T Cov g)), empty where the quantity is not determined; and `hessian` the
// Gauss-Newton Hessian of the fit's cost (J^T diag(w^2 rho') J) in internal coordinates.
// `value_z` (default z): the result, at which the derived quantities' values are given when
// the covariance comes from an earlier point z.
Uncertainty compute_uncertainty(const Problem& problem, const double* z, const Options& options,
                                std::vector<Eigen::VectorXd>* derived_steps = nullptr,
                                Eigen::MatrixXd* hessian = nullptr,
                                const double* value_z = nullptr);

}  // namespace kolsky::calibrate::detail
