// Options, statuses and regions: invalid options refused, invalid points carry no numbers,
// separate ROI regions get their own seeds, the specimen mask follows the camera placement.
#include "kolsky/dic/correlate.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "dic_test_util.h"
#include "kolsky/data/geometry.h"

namespace kolsky::dic {
namespace {

TEST(Options, ValidateRejectsBadValues) {
  std::string error;
  EXPECT_TRUE(Options{}.validate(&error));
  Options o;
  o.subset_radius_px = 2;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_NE(error.find("subset radius"), std::string::npos);
  o = Options{};
  o.spacing_px = 0;
  EXPECT_FALSE(o.validate(&error));
  o = Options{};
  o.num_threads = 0;
  EXPECT_FALSE(o.validate(&error));
  o = Options{};
  o.min_correlation = 1.5;
  EXPECT_FALSE(o.validate(&error));
  const cv::Mat img(32, 32, CV_8U, cv::Scalar(0));
  o = Options{};
  o.spacing_px = -1;
  EXPECT_THROW(Correlator(img, whole_frame_roi(32, 32), o), std::invalid_argument);
}

TEST(Options, DefaultsFollowNcorr) {
  const Options o;
  EXPECT_EQ(o.subset_radius_px, 24);
  EXPECT_EQ(o.spacing_px, 3);
  EXPECT_EQ(o.interpolation, Interpolation::biquintic);
}

// Ncorr's heuristic (ncorr_gui_setdicparams.m): radius round((w + h) / 70) in [10, 200], grid
// step round((w + h - 400) / 800) + 1 with the skip in [0, 20]; the values below are worked by
// hand from that formula.
TEST(Options, NcorrDefaultsForFrameSizes) {
  const NcorrDefaults kirana = ncorr_defaults(924, 768);  // (1692 / 70 = 24.2, 1292 / 800 = 1.6)
  EXPECT_EQ(kirana.subset_radius_px, 24);
  EXPECT_EQ(kirana.spacing_px, 3);
  const Options o;
  EXPECT_EQ(o.subset_radius_px, kirana.subset_radius_px);
  EXPECT_EQ(o.spacing_px, kirana.spacing_px);
  const NcorrDefaults square = ncorr_defaults(512, 512);  // 14.6 -> 15; 0.78 -> 1
  EXPECT_EQ(square.subset_radius_px, 15);
  EXPECT_EQ(square.spacing_px, 2);
  const NcorrDefaults tiny = ncorr_defaults(100, 100);  // 2.9 -> 10 (minimum); -0.25 -> 0
  EXPECT_EQ(tiny.subset_radius_px, 10);
  EXPECT_EQ(tiny.spacing_px, 1);
  const NcorrDefaults big = ncorr_defaults(4000, 3000);  // 100; 8.25 -> 8
  EXPECT_EQ(big.subset_radius_px, 100);
  EXPECT_EQ(big.spacing_px, 9);
  const NcorrDefaults huge = ncorr_defaults(20000, 20000);  // 285.7 -> 200; 49.5 -> 20
  EXPECT_EQ(huge.subset_radius_px, 200);
  EXPECT_EQ(huge.spacing_px, 21);
}

// The propagation units (bands) are fixed independently of num_threads and never share points,
// so 1, 2 and 3 threads give bit-identical fields.
TEST(Threads, ResultsDoNotDependOnThreadCount) {
  const int size = 220;
  const SpecklePattern pattern(testing::test_speckle(size, 11));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 2;
  r.noise_std = 0.01;
  const cv::Mat reference = render_speckle(pattern, r);
  r.noise_seed = 5;
  const cv::Mat deformed =
      render_speckle(pattern, r,
                     fields::sum(fields::translation(1.3, -0.6),
                                 fields::homogeneous_strain(0.004, -0.003, 0.001, 110, 110)));
  Options o;
  o.subset_radius_px = 10;
  o.spacing_px = 4;
  for (Interpolation interpolation : {Interpolation::bicubic, Interpolation::biquintic}) {
    o.interpolation = interpolation;
    std::vector<FrameResult> results;
    for (int threads : {1, 2, 3}) {
      o.num_threads = threads;
      const Correlator c(reference, whole_frame_roi(size, size), o);
      results.push_back(c.correlate(deformed));
    }
    const FrameResult& one = results[0];
    EXPECT_EQ(one.summary.units, 4);  // 55 x 55 points: four bands
    EXPECT_GT(one.field.valid_count(), 0.85 * one.field.status.size());
    for (std::size_t t = 1; t < results.size(); ++t) {
      const FrameResult& other = results[t];
      EXPECT_EQ(other.summary.units, one.summary.units);
      EXPECT_EQ(other.seed_points, one.seed_points);
      ASSERT_EQ(other.field.status.size(), one.field.status.size());
      int differing = 0;
      for (std::size_t k = 0; k < one.field.status.size(); ++k) {
        const auto& a = one.field.solution[k];
        const auto& b = other.field.solution[k];
        const bool same = one.field.status[k] == other.field.status[k] &&
                          a.has_value() == b.has_value() &&
                          (!a || (a->p.u == b->p.u && a->p.v == b->p.v && a->p.ux == b->p.ux &&
                                  a->p.uy == b->p.uy && a->p.vx == b->p.vx && a->p.vy == b->p.vy &&
                                  a->zncc == b->zncc && a->iterations == b->iterations));
        differing += !same;
      }
      EXPECT_EQ(differing, 0) << interpolation_name(interpolation) << ", thread count " << t + 1;
    }
  }
}

TEST(Regions, SeparateRegionsCorrelatedSeparatelyAndFlatAreaInvalid) {
  const int size = 160;
  const SpecklePattern pattern(testing::test_speckle(size));
  RenderOptions r;
  r.width_px = r.height_px = size;
  r.supersampling = 2;
  r.noise_std = 0.01;
  cv::Mat reference = render_speckle(pattern, r);
  // Left and right blocks move differently; the mask keeps them apart.
  cv::Mat deformed = render_speckle(pattern, r, [](double x, double) {
    return x < 80 ? Displacement{0.4, -0.3} : Displacement{-1.6, 2.2};
  });
  cv::Mat mask(size, size, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(10, 10, 60, 140), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(90, 10, 60, 140), cv::Scalar(255), cv::FILLED);
  const Roi roi = make_roi(mask);
  EXPECT_EQ(roi.region_count, 2);
  Options o;
  o.subset_radius_px = 10;
  o.spacing_px = 5;
  const Correlator c(reference, roi, o);
  const FrameResult res = c.correlate(deformed);
  EXPECT_EQ(res.summary.units, 2);
  EXPECT_EQ(res.summary.units_seeded, 2);
  int valid = 0;
  for (std::size_t k = 0; k < c.grid().size(); ++k) {
    const auto& p = res.field.solution[k];
    ASSERT_EQ(p.has_value(), res.field.status[k] == PointStatus::valid);
    if (!p) continue;
    ++valid;
    const bool left = c.grid().x_px[k] < 80;
    EXPECT_NEAR(p->p.u, left ? 0.4 : -1.6, 0.05)
        << "(" << c.grid().x_px[k] << ", " << c.grid().y_px[k] << "), " << p->pixels << " pixels"
        << (p->truncated_at_discontinuity ? ", split" : "");
    EXPECT_NEAR(p->p.v, left ? -0.3 : 2.2, 0.05);
  }
  EXPECT_GT(valid, 0.9 * c.grid().size());
  // A textureless deformed image: every point invalid, none with numbers.
  const FrameResult flat = c.correlate(cv::Mat(size, size, CV_16U, cv::Scalar(100)));
  EXPECT_EQ(flat.field.valid_count(), 0u);
  EXPECT_EQ(flat.summary.termination, Termination::no_valid_points);
  for (const auto& p : flat.field.solution) EXPECT_FALSE(p.has_value());
}

TEST(Regions, SpecimenMaskPlacedByCamera) {
  data::Specimen s;
  s.outline.shape = data::OutlineShape::disc;
  s.outline.diameter_m = 0.01;  // 100 px at 0.1 mm/px
  data::EllipseFlaw hole;
  hole.centre_m = {0.002, 0.002};  // 20 px right, 20 px up of the centre
  hole.axis_1_m = hole.axis_2_m = 0.002;
  s.flaws.push_back(hole);
  data::Camera cam;
  cam.pixel_size_m = 1e-4;
  cam.specimen_centre_px = {60.0, 55.0};
  const cv::Mat m = specimen_mask(s, cam, 120, 110);
  EXPECT_EQ(m.at<unsigned char>(55, 60), 255);
  EXPECT_EQ(m.at<unsigned char>(55, 60 + 49), 255);
  EXPECT_EQ(m.at<unsigned char>(55, 60 + 51), 0);
  EXPECT_EQ(m.at<unsigned char>(55 - 20, 60 + 20), 0);  // image y downward: the hole is above
  EXPECT_EQ(m.at<unsigned char>(55 + 20, 60 + 20), 255);
  EXPECT_NEAR(cv::countNonZero(m), 3.14159 * 50 * 50 - 3.14159 * 10 * 10, 150);
}

}  // namespace
}  // namespace kolsky::dic
