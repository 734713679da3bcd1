#pragma once
// Strains from grid displacements by a least-squares plane fit (Ncorr's strain window):
// u and v are each fitted by a + b dx + c dy over the valid grid points within `radius`
// lattice steps of a point (a disc) and connected to it through valid points, which keeps
// the window from reaching across invalid bands such as cracks. Gradients are with respect to
// reference coordinates; F = I + grad u.
#include <optional>
#include <vector>

#include "kolsky/dic/correlate.h"
#include "kolsky/dic/speckle.h"

namespace kolsky::dic {

struct StrainOptions {
  int radius_grid_points = 5;  // strain window radius in grid steps
  int min_points = 6;          // fewer valid points in the window: no strain (nullopt)
  bool validate(std::string* error) const;
};

struct DisplacementGradient {
  double ux = 0.0, uy = 0.0, vx = 0.0, vy = 0.0;
};

struct StrainTensor {
  double xx = 0.0, yy = 0.0, xy = 0.0;  // tensor components (xy = half the engineering shear)
};

// Green-Lagrange E = (F^T F - I) / 2 and Eulerian-Almansi e = (I - F^-T F^-1) / 2.
StrainTensor green_lagrange(const DisplacementGradient& g);
StrainTensor eulerian_almansi(const DisplacementGradient& g);

struct StrainField {
  std::vector<std::optional<DisplacementGradient>> gradient;
  std::vector<std::optional<StrainTensor>> green_lagrange;
  std::vector<std::optional<StrainTensor>> eulerian_almansi;
};

// `displacement[k]` for grid point k (nullopt where invalid).
StrainField compute_strains(const Grid& grid,
                            const std::vector<std::optional<Displacement>>& displacement,
                            const StrainOptions& options);

}  // namespace kolsky::dic
