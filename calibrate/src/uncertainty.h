#pragma once
// Internal: covariance, correlation and identifiability at the end of a fit
// (docs/calibration.md, "Uncertainty").
#include "kolsky/calibrate/calibrator.h"
#include "problem.h"

namespace kolsky::calibrate::detail {

// Envelope quantities over several shots (docs/calibration.md, "Several shots"): tau_s at each
// labelled pressure (a shot's median shear-break pressure), "shear_strength_at@LABEL", and the
// secant slope of tau_s between consecutive ones, "envelope_slope@LABEL1..LABEL2", derived like
// the single shot's (DerivedQuantity), after them.
struct EnvelopeExtras {
  std::vector<std::pair<std::string, double>> pressures_Pa;  // (label, P), ascending P
};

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
                                Eigen::MatrixXd* hessian = nullptr, const double* value_z = nullptr,
                                const EnvelopeExtras* extras = nullptr);

}  // namespace kolsky::calibrate::detail
