// /dic written and read by the dic module (dic/case_io.h): a record written through a
// transaction reads back as written, frame rows trimmed to the frames done; a file of the wrong
// shape is refused naming the dataset; older files' names are read.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "kolsky/dic/case_io.h"
#include "kolsky/dic/roi.h"
#include "test_support.h"

namespace kolsky::dic {
namespace {
using ::testing::HasSubstr;

// A frame of `grid` whose point k moved by (k + frame / 10, -k) px; every third point invalid.
FrameOutput frame_output(const Grid& grid, int frame) {
  FrameOutput out;
  out.frame = frame;
  out.reference_frame = 0;
  out.point.resize(grid.size());
  out.status.assign(grid.size(), PointStatus::valid);
  out.strains.green_lagrange.resize(grid.size());
  out.strains.eulerian_almansi.resize(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (k % 3 == 2) {
      out.status[k] = PointStatus::low_correlation;
      continue;
    }
    TrackedPoint p;
    p.u = static_cast<double>(k) + frame / 10.0;
    p.v = -static_cast<double>(k);
    p.zncc = 0.99;
    out.point[k] = p;
  }
  return out;
}

TEST(DicCaseIo, AnInterruptedRecordReadsBackAsWrittenWithTheFramesDone) {
  testing::ScratchDir dir("dic-case-io");
  const Grid grid = make_grid(whole_frame_roi(40, 30), 10);
  ASSERT_GT(grid.size(), 6u);
  DicCaseRecord record;
  record.start(grid, 3);
  record.times_s = {0.0, 1e-6, 2e-6, 3e-6};
  record.subset_radius_px = 8;
  record.spacing_px = 10;
  record.add(frame_output(grid, 1));
  record.add(frame_output(grid, 2));
  record.trim();
  record.interrupted = true;
  {
    data::CaseTransaction t(dir / "c.h5");
    t.replace("/dic", [&](data::GroupWriter& g) { write_dic_group(g, record); });
    t.commit();
  }
  const data::CaseReader reader(dir / "c.h5");
  EXPECT_EQ(reader.attribute_string("/dic", "termination"), "interrupted");
  EXPECT_EQ(reader.attribute_int("/dic", "frames_requested"), 3);
  const auto fields = read_dic_fields(reader);
  ASSERT_TRUE(fields.has_value());
  ASSERT_EQ(fields->u_px.rows(), 2);
  ASSERT_EQ(fields->u_px.cols(), static_cast<Eigen::Index>(grid.size()));
  EXPECT_EQ(fields->frame_time_s, (std::vector<double>{1e-6, 2e-6}));
  EXPECT_EQ(fields->frame_time_unit, "s");
  EXPECT_EQ(fields->camera_frame, (std::vector<std::int64_t>{1, 2}));
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    EXPECT_EQ(fields->x_px[k], grid.x_px[k]);
    EXPECT_EQ(fields->grid_col[k], grid.lattice_i[k]);
    if (k % 3 == 2) {
      EXPECT_EQ(fields->valid(1, i), 0);
      EXPECT_TRUE(std::isnan(fields->u_px(1, i)));
    } else {
      EXPECT_EQ(fields->valid(1, i), 1);
      EXPECT_DOUBLE_EQ(fields->u_px(1, i), static_cast<double>(k) + 0.2);
      EXPECT_DOUBLE_EQ(fields->v_px(0, i), -static_cast<double>(k));
    }
  }
  const auto xdmf = write_dic_xdmf(dir / "c.h5", record);
  EXPECT_EQ(xdmf, dir / "c.dic.xdmf");
  EXPECT_THAT(testing::read_text_file(xdmf), HasSubstr("/dic/frames/0002/displacement_px"));
}

TEST(DicCaseIo, NoDicIsNoneAndAWrongShapeIsNamed) {
  testing::ScratchDir dir("dic-case-io-shapes");
  data::update_case_file(dir / "c.h5", "/experiment", [](data::GroupWriter&) {});
  EXPECT_FALSE(read_dic_fields(data::CaseReader(dir / "c.h5")).has_value());
  // Older files: frame_time, no grid indices or camera frames.
  data::update_case_file(dir / "c.h5", "/dic", [](data::GroupWriter& g) {
    g.write("x_px", std::vector<double>{1, 2, 3}, "px");
    g.write("y_px", std::vector<double>{1, 1, 1}, "px");
    g.write("u_px", data::RowMatrixXd(data::RowMatrixXd::Zero(2, 3)), "px");
    g.write("v_px", data::RowMatrixXd(data::RowMatrixXd::Zero(2, 3)), "px");
    g.write("valid", data::RowMatrixXi(data::RowMatrixXi::Ones(2, 3)), "1");
    g.write("frame_time", std::vector<double>{1e-6, 2e-6}, "s");
  });
  const auto old = read_dic_fields(data::CaseReader(dir / "c.h5"));
  ASSERT_TRUE(old.has_value());
  EXPECT_TRUE(old->grid_row.empty());
  EXPECT_EQ(old->frame_time_s.size(), 2u);
  data::update_case_file(dir / "c.h5", "/dic", [](data::GroupWriter& g) {
    g.write("x_px", std::vector<double>{1, 2, 3}, "px");
    g.write("y_px", std::vector<double>{1, 1, 1}, "px");
    g.write("u_px", data::RowMatrixXd(data::RowMatrixXd::Zero(2, 3)), "px");
    g.write("v_px", data::RowMatrixXd(data::RowMatrixXd::Zero(2, 3)), "px");
    g.write("valid", data::RowMatrixXi(data::RowMatrixXi::Ones(2, 3)), "1");
    g.write("frame_time_s", std::vector<double>{1e-6}, "s");  // one time for two frames
  });
  try {
    read_dic_fields(data::CaseReader(dir / "c.h5"));
    FAIL() << "a short frame_time_s was read";
  } catch (const data::CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dataset /dic/frame_time_s has 1 times for the 2 frames"));
  }
}

}  // namespace
}  // namespace kolsky::dic
