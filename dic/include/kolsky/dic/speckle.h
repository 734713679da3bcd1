#pragma once
// Synthetic speckle images for verification, benchmarks and synthetic experiments. The pattern
// is analytic (a sum of Gaussian spots at fixed random positions), so a deformed image is
// rendered by evaluating it at exactly displaced material coordinates with pixel integration
// (supersampling), never by interpolating a reference image. Coordinates in pixels, pixel
// centres at integers, x to the right, y downward (as in BSplineImage).
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace kolsky::dic {

struct Displacement {
  double u = 0.0;  // px, along x
  double v = 0.0;  // px, along y (downward)
};

// u(X): displacement of the material point at reference position X (px).
using DisplacementField = std::function<Displacement(double x_px, double y_px)>;

namespace fields {
DisplacementField translation(double u_px, double v_px);
// Linear field u = grad * (X - centre): [ux uy; vx vy].
DisplacementField linear(double ux, double uy, double vx, double vy, double centre_x_px,
                         double centre_y_px);
// Homogeneous small-strain field: ux = exx, vy = eyy, uy = vx = exy (tensor shear strain).
DisplacementField homogeneous_strain(double exx, double eyy, double exy, double centre_x_px,
                                     double centre_y_px);
// Exact rigid rotation by angle (positive turns +x toward +y, i.e. clockwise on screen).
DisplacementField rotation(double angle_rad, double centre_x_px, double centre_y_px);
// u = a * sin(2 pi (k . X) / wavelength + phase) with k the unit vector at `direction_rad`
// from +x; the displacement itself is (amplitude_u_px, amplitude_v_px) times that sine.
DisplacementField sinusoid(double amplitude_u_px, double amplitude_v_px, double wavelength_px,
                           double direction_rad, double phase_rad = 0.0);
// A displacement jump across the line through (x0, y0) at `angle_rad` from +x: material on the
// side the line's left normal (-sin, cos) points to moves by (jump_u_px, jump_v_px), the other
// side does not move.
DisplacementField crack(double x0_px, double y0_px, double angle_rad, double jump_u_px,
                        double jump_v_px);
DisplacementField sum(DisplacementField a, DisplacementField b);
}  // namespace fields

struct SpeckleOptions {
  // Material region covered with spots (reference coordinates), with margin for inflow.
  double x_min_px = -64.0, y_min_px = -64.0, x_max_px = 1024.0, y_max_px = 1024.0;
  double spot_sigma_px = 1.5;   // Gaussian radius parameter of a spot, varied by +-25 %
  double spots_per_px2 = 0.05;  // spot density
  double background = 0.15;     // intensity without spots, fraction of full scale
  double contrast = 0.75;       // intensity = background + contrast * (1 - exp(-S))
  std::uint64_t seed = 12345;
};

// I(X) = background + contrast * (1 - exp(-S(X))), S a sum of Gaussian spots; I in [0, 1].
class SpecklePattern {
 public:
  explicit SpecklePattern(const SpeckleOptions& options);
  double intensity(double x_px, double y_px) const;
  const SpeckleOptions& options() const { return options_; }

 private:
  struct Spot {
    double x, y, inv_two_sigma2, amplitude;
  };
  SpeckleOptions options_;
  double cell_ = 1.0;
  double cutoff2_ = 1.0;
  int cells_x_ = 0, cells_y_ = 0;
  std::vector<int> cell_start_;  // CSR over cells
  std::vector<Spot> spots_;
};

struct RenderOptions {
  int width_px = 256;
  int height_px = 256;
  int supersampling = 4;           // n x n samples per pixel (pixel integration)
  double blur_sigma_px = 0.0;      // Gaussian optical blur after integration, 0 = none
  double noise_std = 0.0;          // Gaussian noise, standard deviation as fraction of full scale
  double poisson_full_well = 0.0;  // photo-electrons at full scale; 0 = no shot noise
  int bit_depth = 8;               // 8, 10, 12 or 16; values 0 .. 2^bit_depth - 1
  std::uint64_t noise_seed = 1;
  double gap_intensity = 0.0;  // where no material maps to a pixel (open crack)
};

// Renders the body deformed by `field` (empty = undeformed): pixel value at x is the integral
// over the pixel of I(X(x)), X(x) the material point with X + u(X) = x found by fixed-point
// iteration (Newton where that diverges, e.g. large rotations). Returns CV_16U (all bit depths, in
// a 16-bit container). Throws std::invalid_argument on bad options. OpenMP over rows with
// `num_threads` (0 = default).
cv::Mat render_speckle(const SpecklePattern& pattern, const RenderOptions& options,
                       const DisplacementField& field = {}, int num_threads = 0);

// Inverse map: X with X + u(X) = (x, y); false when the iteration does not converge (a point
// in an open crack, or |grad u| too large).
bool material_point(const DisplacementField& field, double x_px, double y_px, double* X, double* Y);

}  // namespace kolsky::dic
