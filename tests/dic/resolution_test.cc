// Spatial resolution: sinusoidal displacements of several wavelengths measured with several
// subset sizes. A first-order subset on a circle of radius R returns, to first order, the
// disc average of the field, so the measured amplitude ratio follows the analytic transfer
// function H(kR) = 2 J1(kR) / (kR) (k = 2 pi / wavelength); the test checks that and prints
// the table of docs/validation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dic_test_util.h"

namespace kolsky::dic {
namespace {

constexpr double kTransferTolerance = 0.06;  // absolute, on the amplitude ratio

double transfer(double wavelength, int radius) {
  const double kr = 2.0 * 3.14159265358979323846 / wavelength * radius;
  return 2.0 * std::cyl_bessel_j(1.0, kr) / kr;
}

TEST(Resolution, SinusoidAmplitudeFollowsDiscAverage) {
  const int size = 200;
  const double amplitude = 0.5;
  const SpecklePattern pattern(testing::test_speckle(size));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 3;
  r.noise_std = 0.005;
  r.bit_depth = 12;
  const cv::Mat reference = render_speckle(pattern, r);
  for (double wavelength : {40.0, 80.0}) {
    // v varies along x: v = A sin(2 pi x / wavelength).
    const cv::Mat deformed =
        render_speckle(pattern, r, fields::sinusoid(0.0, amplitude, wavelength, 0.0));
    for (int radius : {8, 12, 16}) {
      Options o;
      o.subset_radius_px = radius;
      o.spacing_px = 4;
      o.num_threads = 2;
      // The subset's spatial filter is measured, so no part of a subset is cut away: neither
      // the truncation nor the discontinuity pass (which splits subsets that a field this
      // curved, 8 % shear over 10 px, lets two half-subsets disagree across).
      o.truncate_discontinuities = false;
      o.resolve_discontinuities = false;
      const Correlator c(reference, whole_frame_roi(size, size), o);
      const FrameResult res = c.correlate(deformed);
      // Least-squares amplitude of sin(kx) and cos(kx) fitted to v over valid points.
      double ss = 0, sc = 0, cc = 0, vs = 0, vc = 0;
      const double k = 2.0 * 3.14159265358979323846 / wavelength;
      int n = 0;
      for (std::size_t q = 0; q < res.field.status.size(); ++q) {
        const auto& p = res.field.solution[q];
        if (!p || p->truncated_at_roi) continue;
        const double s = std::sin(k * c.grid().x_px[q]), co = std::cos(k * c.grid().x_px[q]);
        ss += s * s;
        sc += s * co;
        cc += co * co;
        vs += p->p.v * s;
        vc += p->p.v * co;
        ++n;
      }
      const double det = ss * cc - sc * sc;
      const double a = (vs * cc - vc * sc) / det, b = (vc * ss - vs * sc) / det;
      const double ratio = std::hypot(a, b) / amplitude;
      std::printf(
          "wavelength %.0f px, subset radius %d px: amplitude ratio %.3f (disc average "
          "%.3f, %d points)\n",
          wavelength, radius, ratio, transfer(wavelength, radius), n);
      ASSERT_GT(n, 300);
      EXPECT_NEAR(ratio, transfer(wavelength, radius), kTransferTolerance);
    }
  }
}

}  // namespace
}  // namespace kolsky::dic
