// `[[stress_path]]` scenario keys (docs/scenario-format.md): the study scenarios' two paths,
// polylines in mm converted to m, and every bad input named by file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "kolsky/data/error.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky::data {
namespace {

using ::testing::HasSubstr;

constexpr double kExact = 1e-15;  // m: mm to m is one multiplication

TEST(StressPathKeys, StudyScenesCarryTheTwoFlawPaths) {
  for (const char* scene :
       {"specimen-I-050MPa.toml", "specimen-II-100MPa.toml", "specimen-III-150MPa.toml"}) {
    SCOPED_TRACE(scene);
    const Scenario s = load_scenario(kolsky::testing::scenario_dir() / "study" / scene);
    ASSERT_EQ(s.stress_paths.size(), 2u);
    EXPECT_EQ(s.stress_paths[0].name, "perpendicular_flaw");
    EXPECT_EQ(s.stress_paths[0].from_flaw, "perpendicular_flaw");
    EXPECT_EQ(s.stress_paths[0].count, 11);
    EXPECT_NEAR(s.stress_paths[0].offset_m, -1e-3, kExact);
    EXPECT_EQ(s.stress_paths[1].from_flaw, "inclined_flaw");
    EXPECT_NEAR(s.stress_paths[1].offset_m, 1e-3, kExact);
    EXPECT_TRUE(s.stress_paths[1].polyline_m.empty());
  }
}

// A study scene with its paths replaced by `paths` (arrays of tables replace the base's).
Scenario with_paths(const std::string& paths) {
  return parse_scenario("base = \"specimen-III-100MPa.toml\"\n" + paths, "paths.toml",
                        kolsky::testing::scenario_dir() / "study");
}

TEST(StressPathKeys, PolylineInMillimetresAndDefaultCount) {
  const Scenario s =
      with_paths("[[stress_path]]\nname = \"axis\"\npoints_mm = [[-30, 0], [0, 2.5], [30, 0]]\n");
  ASSERT_EQ(s.stress_paths.size(), 1u);
  const auto& p = s.stress_paths[0];
  EXPECT_EQ(p.count, 11);
  ASSERT_EQ(p.polyline_m.size(), 3u);
  EXPECT_NEAR(p.polyline_m[0].x, -0.030, kExact);
  EXPECT_NEAR(p.polyline_m[1].y, 0.0025, kExact);
  EXPECT_TRUE(p.from_flaw.empty());
  // The merged scenario keeps the path: an override round trip does not lose it.
  const Scenario o = override_scenario(s, {{"mesh.max_element_size_mm", 2.0}});
  ASSERT_EQ(o.stress_paths.size(), 1u);
  EXPECT_EQ(o.stress_paths[0].polyline_m.size(), 3u);
}

struct BadPath {
  std::string label, text, key, words;
};

TEST(StressPathKeys, BadPathsNameFileLineAndKey) {
  const BadPath cases[] = {
      {"both",
       "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"hole\"\npoints_mm = [[0, 0], [1, 0]]\n",
       "stress_path[0]", "not both"},
      {"neither", "[[stress_path]]\nname = \"p\"\n", "stress_path[0]", "either"},
      {"unknown flaw", "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"crack\"\n",
       "stress_path[0].from_flaw", "no slot named 'crack'"},
      {"flaw not a slot", "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"hole\"\n",
       "stress_path[0].from_flaw", "no slot named 'hole'"},
      {"outside", "[[stress_path]]\nname = \"p\"\npoints_mm = [[0, 0], [40, 0]]\n",
       "stress_path[0].points_mm", "outside the specimen outline"},
      {"one point", "[[stress_path]]\nname = \"p\"\npoints_mm = [[0, 0]]\n",
       "stress_path[0].points_mm", "at least two points"},
      {"zero length", "[[stress_path]]\nname = \"p\"\npoints_mm = [[1, 1], [1, 1]]\n",
       "stress_path[0].points_mm", "zero length"},
      {"not pairs", "[[stress_path]]\nname = \"p\"\npoints_mm = [[0, 0, 1], [1, 0, 1]]\n",
       "stress_path[0].points_mm", "[x, y] pairs"},
      {"count", "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"inclined_flaw\"\ncount = 1\n",
       "stress_path[0].count", "count"},
      {"bad name", "[[stress_path]]\nname = \"a b\"\nfrom_flaw = \"inclined_flaw\"\n",
       "stress_path[0].name", "letters, digits"},
      {"offset on a polyline",
       "[[stress_path]]\nname = \"p\"\npoints_mm = [[0, 0], [1, 0]]\noffset_mm = 1\n",
       "stress_path[0].offset_mm", "from_flaw paths only"},
      {"duplicate",
       "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"inclined_flaw\"\n"
       "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"perpendicular_flaw\"\n",
       "stress_path[1].name", "two stress paths are named 'p'"},
      {"typo", "[[stress_path]]\nname = \"p\"\nfrom_flaw = \"inclined_flaw\"\ncont = 5\n",
       "stress_path[0].cont", "did you mean 'count'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.label);
    try {
      with_paths(c.text);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.file(), HasSubstr("paths.toml"));
      EXPECT_GT(e.line(), 1) << e.what();
      EXPECT_EQ(e.key(), c.key) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(c.words));
    }
  }
}

}  // namespace
}  // namespace kolsky::data
