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
    EXPECT_NEAR(p->p.u, left ? 0.4 : -1.6, 0.05);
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
