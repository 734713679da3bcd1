// The HDF5 case file: round trips, units on every dataset, atomic updates, schema versions.
#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/data/xdmf.h"
#include "test_support.h"

namespace kolsky::data {
namespace {
using ::testing::HasSubstr;

TEST(CaseFile, RoundTripsEveryStoredType) {
  testing::ScratchDir dir("case-roundtrip");
  const auto path = dir / "case.h5";
  RowMatrixXd matrix(3, 2);
  matrix << 1.5, -2.0, 3.25, 4.0, 1e-300, 6.0;
  RowMatrixXi indices(2, 3);
  indices << 0, 1, 2, 2, 3, 4000000000LL;
  update_case_file(path, "/experiment/gauges", [&](GroupWriter& g) {
    g.write("time", std::vector<double>{0.0, 1e-7, 2e-7}, "s");
    g.write("matrix", matrix, "m");
    g.write("triangles", indices, "1");
    g.write("flags", std::vector<std::int64_t>{1, 0, 1}, "1");
    g.write_strings("names", {"incident", "transmitted", "ünïcode"});
    g.write_text("note", "multi\nline");
    g.set_attribute("sample_interval_s", 1e-7);
    g.set_attribute("count", std::int64_t{3});
    g.set_attribute("source", std::string("scope.csv"));
    g.subgroup("inner").write("empty", std::vector<double>{}, "Pa");
  });
  CaseReader r(path);
  EXPECT_EQ(r.schema_version(), kCaseSchemaVersion);
  EXPECT_EQ(r.read_vector("/experiment/gauges/time"), (std::vector<double>{0.0, 1e-7, 2e-7}));
  EXPECT_EQ(r.read_matrix("/experiment/gauges/matrix"), matrix);
  EXPECT_EQ(r.read_int_matrix("/experiment/gauges/triangles"), indices);
  EXPECT_EQ(r.read_int_vector("/experiment/gauges/flags"), (std::vector<std::int64_t>{1, 0, 1}));
  EXPECT_EQ(r.read_strings("/experiment/gauges/names"),
            (std::vector<std::string>{"incident", "transmitted", "ünïcode"}));
  EXPECT_EQ(r.read_text("/experiment/gauges/note"), "multi\nline");
  EXPECT_EQ(r.attribute_double("/experiment/gauges", "sample_interval_s"), 1e-7);
  EXPECT_EQ(r.attribute_int("/experiment/gauges", "count"), 3);
  EXPECT_EQ(r.attribute_string("/experiment/gauges", "source"), "scope.csv");
  EXPECT_TRUE(r.read_vector("/experiment/gauges/inner/empty").empty());
  EXPECT_EQ(r.unit("/experiment/gauges/time"), "s");
  EXPECT_EQ(r.unit("/experiment/gauges/matrix"), "m");
  EXPECT_EQ(r.unit("/experiment/gauges/names"), "text");
}

TEST(CaseFile, EveryDatasetCarriesAUnit) {
  testing::ScratchDir dir("case-units");
  const auto path = dir / "case.h5";
  write_setup(path, load_scenario(testing::scenario_dir() / "study" / "specimen-I-100MPa.toml"));
  update_case_file(path, "/dic",
                   [](GroupWriter& g) { g.write("u", std::vector<double>{1}, "px"); });
  CaseReader r(path);
  int datasets = 0;
  for (const auto& object : r.list()) {
    if (!r.has_attribute(object, "unit")) continue;
    ++datasets;
    EXPECT_FALSE(r.unit(object).empty()) << object;
  }
  EXPECT_GE(datasets, 8);
  for (const char* group :
       {"/setup", "/experiment", "/dic", "/simulation", "/calibration", "/comparison"}) {
    EXPECT_TRUE(r.exists(group)) << group;
  }
}

TEST(CaseFile, ScenarioRoundTripsThroughSetup) {
  testing::ScratchDir dir("case-setup");
  const auto path = dir / "case.h5";
  const Scenario original =
      load_scenario(testing::scenario_dir() / "study" / "specimen-III-150MPa.toml");
  write_setup(path, original);
  CaseReader r(path);
  const Scenario back = read_setup(r);
  EXPECT_EQ(back.name, original.name);
  EXPECT_EQ(back.resolved.size(), original.resolved.size());
  for (std::size_t i = 0; i < back.resolved.size() && i < original.resolved.size(); ++i) {
    EXPECT_EQ(back.resolved[i].key, original.resolved[i].key);
    EXPECT_EQ(back.resolved[i].file_value, original.resolved[i].file_value);
    EXPECT_EQ(back.resolved[i].assumed, original.resolved[i].assumed);
  }
  EXPECT_EQ(back.loading.peak_Pa, original.loading.peak_Pa);
  EXPECT_EQ(back.specimen.flaws.size(), original.specimen.flaws.size());
  EXPECT_EQ(std::get<SlotFlaw>(back.specimen.flaws[1]).angle_rad,
            std::get<SlotFlaw>(original.specimen.flaws[1]).angle_rad);
  EXPECT_EQ(back.camera.specimen_centre_px.x, original.camera.specimen_centre_px.x);
  EXPECT_EQ(r.read_strings("/setup/resolved/key").size(), original.resolved.size());
}

TEST(CaseFile, AStageUpdateKeepsTheOtherStages) {
  testing::ScratchDir dir("case-stages");
  const auto path = dir / "case.h5";
  update_case_file(path, "/experiment/gauges", [](GroupWriter& g) {
    g.write("a", std::vector<double>{1, 2}, "1");
  });
  update_case_file(path, "/experiment/pulses",
                   [](GroupWriter& g) { g.write("b", std::vector<double>{3}, "1"); });
  update_case_file(path, "/experiment/pulses",
                   [](GroupWriter& g) { g.write("c", std::vector<double>{4}, "1"); });
  CaseReader r(path);
  EXPECT_EQ(r.read_vector("/experiment/gauges/a"), (std::vector<double>{1, 2}));
  EXPECT_FALSE(r.exists("/experiment/pulses/b"));  // the stage replaced its own group
  EXPECT_EQ(r.read_vector("/experiment/pulses/c"), (std::vector<double>{4}));
}

TEST(CaseFile, AnInterruptedWriteLeavesTheEarlierFileIntact) {
  testing::ScratchDir dir("case-interrupt");
  const auto path = dir / "case.h5";
  update_case_file(path, "/simulation", [](GroupWriter& g) {
    g.write("x", std::vector<double>{7, 8, 9}, "m");
  });
  const std::string before = testing::read_text_file(path);
  EXPECT_THROW(update_case_file(path, "/simulation",
                                [](GroupWriter& g) {
                                  g.write("x", std::vector<double>(100000, 1.0), "m");
                                  throw std::runtime_error("simulated crash midway");
                                }),
               std::runtime_error);
  EXPECT_EQ(testing::read_text_file(path), before);
  CaseReader r(path);
  EXPECT_EQ(r.read_vector("/simulation/x"), (std::vector<double>{7, 8, 9}));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "case.h5") << "temporary file left behind";
  }
}

TEST(CaseFile, ANewerSchemaIsRefusedWithAClearMessage) {
  testing::ScratchDir dir("case-newer");
  const auto path = dir / "case.h5";
  {
    H5::H5File file(path.string(), H5F_ACC_TRUNC);
    const int version = kCaseSchemaVersion + 1;
    file.createAttribute("kolsky_schema_version", H5::PredType::NATIVE_INT,
                         H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT, &version);
  }
  try {
    CaseReader r(path);
    FAIL() << "accepted a newer schema";
  } catch (const CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("newer Kolsky"));
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
  EXPECT_THROW(update_case_file(path, "/dic", [](GroupWriter&) {}), CaseFileError);
}

TEST(CaseFile, RefusesForeignFilesAndGroupsOutsideTheStages) {
  testing::ScratchDir dir("case-foreign");
  const auto text = dir / "notes.h5";
  testing::write_text_file(text, "not hdf5");
  EXPECT_THROW(update_case_file(text, "/dic", [](GroupWriter&) {}), CaseFileError);
  EXPECT_EQ(testing::read_text_file(text), "not hdf5");
  EXPECT_THROW(update_case_file(dir / "c.h5", "/elsewhere", [](GroupWriter&) {}), CaseFileError);
  EXPECT_THROW(CaseReader(dir / "missing.h5"), CaseFileError);
  update_case_file(dir / "c.h5", "/dic", [](GroupWriter&) {});
  CaseReader r(dir / "c.h5");
  EXPECT_THROW(r.read_vector("/dic/none"), CaseFileError);
}

TEST(Xdmf, SidecarReferencesTheDatasets) {
  testing::ScratchDir dir("xdmf");
  XdmfSeries s;
  s.name = "simulation";
  s.geometry_path = "/simulation/mesh/nodes";
  s.node_count = 4;
  s.topology_path = "/simulation/mesh/triangles";
  s.cell_count = 2;
  s.times_s = {0.0, 1e-6};
  s.attributes = {
      {{"displacement", "/simulation/frames/0000/displacement", XdmfCenter::node, 4, 2}},
      {{"displacement", "/simulation/frames/0001/displacement", XdmfCenter::node, 4, 2}}};
  write_xdmf(dir / "case.xdmf", "case.h5", s);
  const std::string text = testing::read_text_file(dir / "case.xdmf");
  EXPECT_THAT(text, HasSubstr("case.h5:/simulation/frames/0001/displacement"));
  EXPECT_THAT(text, HasSubstr("TopologyType=\"Triangle\" NumberOfElements=\"2\""));
  EXPECT_THAT(text, HasSubstr("<Time Value=\"1e-06\"/>"));
}

}  // namespace
}  // namespace kolsky::data
