// The fault suite against the real `kolsky` binary (issue 27; docs/validation.md "Faults"): a
// full disk, read-only and missing output folders, outputs naming inputs, kills at random points
// of `kolsky simulate`, a case file of another scenario, bad /dic and /experiment/pulses shapes
// in `kolsky report`, and non-finite flags. The data-level half (locks, concurrent writers,
// checksums) is tests/data/case_transaction_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "kolsky/data/case_file.h"
#include "kolsky/data/scenario.h"
#include "test_support.h"

namespace kolsky::pipelines {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

// Tiny runs: a 3 mm mesh of Specimen I for 20 us (about 0.5 s each).
constexpr int kKillTrials = 5;
const char* const kTinyRun = " --element-size-mm 3 --end-time-us 20";

std::string scenario() {
  return (testing::scenario_dir() / "study" / "specimen-I-100MPa.toml").string();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Exit code -1 (run_kolsky) is a death by signal: never acceptable.
void expect_no_crash(const testing::CommandResult& r) {
  EXPECT_NE(r.exit_code, -1) << "kolsky died by a signal:\n" << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("Segmentation")));
}

TEST(Fault, AFullDiskIsAnErrorAndTheEarlierFileIsUntouched) {
  testing::ScratchMount disk("fault-full", 2u << 20);
  testing::ScratchDir plain("fault-full-limit");
  const fs::path dir = disk.mounted() ? disk.path() : plain.path();
  const auto out = dir / "c.h5";
  data::update_case_file(out, "/dic", [](data::GroupWriter& g) {
    g.write("u_px", std::vector<double>(1000, 0.25), "px");
  });
  const std::string before = testing::read_text_file(out);
  // Without a tmpfs, a file-size limit of 1 MiB (ulimit -f counts 1 KiB blocks) does the same.
  const std::string limit = disk.mounted() ? "" : "ulimit -f 1024; ";
  const std::string cmd = limit + "'" + std::string(KOLSKY_BINARY) + "' simulate " + scenario() +
                          kTinyRun + " --out " + out.string() + " 2>&1";
  FILE* pipe = ::popen(("sh -c \"" + cmd + "\"").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 3) << output;
  EXPECT_THAT(output, HasSubstr(out.string() + " is unchanged"));
  EXPECT_THAT(output, Not(HasSubstr("Segmentation")));
  EXPECT_EQ(testing::read_text_file(out), before);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"c.h5"});
}

TEST(Fault, AFullDiskUnderACsvLeavesTheEarlierCsv) {
  testing::ScratchMount disk("fault-csv", 64u << 10);
  if (!disk.mounted()) GTEST_SKIP() << disk.why() << " (the case-file test uses ulimit -f)";
  testing::ScratchDir dir("fault-csv-case");
  const auto csv = disk / "gauges.csv";
  testing::write_text_file(csv, "time_s,incident,transmitted\n0,0,0\n");
  const auto r = testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " +
                                     (dir / "c.h5").string() + " --gauges-csv " + csv.string());
  expect_no_crash(r);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("No space left on device"));
  EXPECT_EQ(testing::read_text_file(csv), "time_s,incident,transmitted\n0,0,0\n");
  EXPECT_EQ(entries(disk.path()), std::vector<std::string>{"gauges.csv"});
}

TEST(Fault, MissingAndReadOnlyOutputFoldersAreFoundBeforeTheRun) {
  testing::ScratchDir dir("fault-folders");
  auto r = testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " +
                               (dir / "no" / "c.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("folder '" + (dir / "no").string() + "' does not exist"));
  EXPECT_THAT(r.output, Not(HasSubstr("blocks"))) << "found only after meshing";

  testing::ScratchMount ro("fault-ro", 1u << 20);
  fs::path read_only;
  if (ro.mounted() && ro.make_read_only()) {
    read_only = ro.path();
  } else if (::geteuid() != 0) {
    read_only = dir / "ro";
    fs::create_directories(read_only);
    fs::permissions(read_only, fs::perms::owner_read | fs::perms::owner_exec);
  } else {
    GTEST_SKIP() << "root without mount: a read-only folder cannot be made";
  }
  for (const std::string flag : {"--out", "--gauges-csv"}) {
    const std::string out = flag == "--out" ? (read_only / "c.h5").string()
                                            : (dir / "c.h5").string() + " --gauges-csv " +
                                                  (read_only / "g.csv").string();
    r = testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("key '" + flag + "'"));
    EXPECT_THAT(r.output, HasSubstr("is not writable"));
    EXPECT_THAT(r.output, Not(HasSubstr("blocks")));
  }
  if (!ro.mounted()) fs::permissions(read_only, fs::perms::owner_all, fs::perm_options::add);
}

TEST(Fault, AnOutputNamingAnInputIsRefused) {
  testing::ScratchDir dir("fault-inputs");
  const auto copy = dir / "scene.toml";
  testing::write_text_file(copy, "base = \"" + scenario() + "\"\nname = \"copy\"\n");
  const std::string text = testing::read_text_file(copy);
  auto r = testing::run_kolsky("simulate " + copy.string() + kTinyRun + " --out " +
                               (dir / "c.h5").string() + " --gauges-csv " + copy.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--gauges-csv'"));
  EXPECT_THAT(r.output, HasSubstr("the scenario"));
  r = testing::run_kolsky("simulate " + copy.string() + kTinyRun + " --out " + copy.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(testing::read_text_file(copy), text);

  const auto gauges = dir / "shot.csv";
  testing::write_text_file(gauges, "time_s,a,b\n0,0,0\n1e-7,0,0\n");
  r = testing::run_kolsky("pulses --gauges " + gauges.string() + " --out " +
                          (dir / "p.h5").string() + " --csv " + gauges.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--csv'"));
  EXPECT_THAT(r.output, HasSubstr("the gauge file"));
  EXPECT_EQ(testing::read_text_file(gauges), "time_s,a,b\n0,0,0\n1e-7,0,0\n");
}

// SIGKILL at random moments of `kolsky simulate` over an earlier result: the case file is the
// earlier run's or the new run's, /setup and /simulation from the same run (end times match).
TEST(Fault, KillsDuringSimulateLeaveTheOldOrTheNewResult) {
  testing::ScratchDir dir("fault-kill");
  const auto out = dir / "c.h5";
  ASSERT_EQ(
      testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " + out.string()).exit_code,
      0);
  // The new run timed once, whole, elsewhere; the kills land from a fifth of it to past its end.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(testing::run_kolsky("simulate " + scenario() +
                                " --element-size-mm 3 --end-time-us 25 --out " +
                                (dir / "timed.h5").string())
                .exit_code,
            0);
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove(dir / "timed.h5");
  fs::remove(dir / "timed.simulation.xdmf");
  std::mt19937 rng(2027);
  std::uniform_real_distribution<double> when(0.2 * run_s, 1.05 * run_s);
  int old_seen = 0, new_seen = 0;
  for (int trial = 0; trial < kKillTrials; ++trial) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::execl(KOLSKY_BINARY, KOLSKY_BINARY, "simulate", scenario().c_str(), "--element-size-mm",
              "3", "--end-time-us", "25", "--out", out.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // its writer child follows
    const data::CaseReader r(out);
    const double end_us = r.attribute_double("/simulation", "end_time_s") * 1e6;
    const data::Scenario setup = data::read_setup(r);
    EXPECT_NEAR(setup.output.end_time_s * 1e6, end_us, 0.5) << "/setup and /simulation mixed";
    (end_us > 22.0 ? new_seen : old_seen) += 1;
    // Whole: every dataset reads (checksums pass).
    for (const auto& p : r.list("/simulation/frames/0000")) {
      if (r.exists(p) && p.find("displacement") != std::string::npos) r.read_matrix(p);
    }
  }
  const auto after =
      testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " + out.string());
  EXPECT_EQ(after.exit_code, 0) << after.output;
  for (const auto& name : entries(dir.path())) {
    EXPECT_TRUE(name == "c.h5" || name == "c.simulation.xdmf") << name << " left behind";
  }
  std::cout << "simulate kills: " << kKillTrials << " over a " << run_s << " s run (old result "
            << old_seen << ", new " << new_seen << ", mixed 0)\n";
}

TEST(Fault, SimulateOntoAnotherScenarioSaysWhatItKeeps) {
  testing::ScratchDir dir("fault-other");
  const auto out = dir / "c.h5";
  data::write_setup(
      out, data::load_scenario(testing::scenario_dir() / "study" / "specimen-II-100MPa.toml"));
  data::update_case_file(
      out, "/dic", [](data::GroupWriter& g) { g.write("u_px", std::vector<double>{1.0}, "px"); });
  const auto r =
      testing::run_kolsky("simulate " + scenario() + kTinyRun + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("holds scenario 'Specimen II (beta = 45 deg), 100 MPa'"));
  EXPECT_THAT(r.output, HasSubstr("it keeps /dic"));
  EXPECT_TRUE(data::CaseReader(out).exists("/dic/u_px"));
}

TEST(Fault, NonFiniteAndZeroFlagsAreRefused) {
  testing::ScratchDir dir("fault-flags");
  const std::string base = "simulate " + scenario() + " --out " + (dir / "c.h5").string();
  for (const std::string flag :
       {"--end-time-us nan", "--element-size-mm nan", "--time-step-ns 0", "--damping-per-us inf"}) {
    const auto r = testing::run_kolsky(base + " " + flag);
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("key '" + flag.substr(0, flag.find(' ')) + "'"));
  }
  EXPECT_FALSE(fs::exists(dir / "c.h5"));
}

// `kolsky report` on shapes a hand-edited or foreign case file may hold.
class ReportShapes : public ::testing::Test {
 protected:
  void SetUp() override { data::write_setup(out_, data::load_scenario(scenario())); }
  void dic(const data::RowMatrixXd& u, const data::RowMatrixXd& valid, std::size_t points) {
    data::update_case_file(out_, "/dic", [&](data::GroupWriter& g) {
      std::vector<double> x(points), y(points);
      std::vector<std::int64_t> row(points, 0), col(points);
      for (std::size_t k = 0; k < points; ++k) {
        x[k] = 10.0 * k;
        col[k] = static_cast<std::int64_t>(k);
      }
      g.write("x_px", x, "px");
      g.write("y_px", y, "px");
      g.write("grid_row", row, "1");
      g.write("grid_col", col, "1");
      g.write("u_px", u, "px");
      g.write("v_px", u, "px");
      g.write("valid", valid, "1");
      g.write("frame_time_s", std::vector<double>(static_cast<std::size_t>(u.rows()), 1e-6), "s");
      g.write("camera_frame", std::vector<std::int64_t>(static_cast<std::size_t>(u.rows()), 1),
              "1");
    });
  }
  testing::CommandResult report() {
    return testing::run_kolsky("report " + out_.string() + " --out " + (dir_ / "r").string());
  }
  testing::ScratchDir dir_{"fault-report"};
  fs::path out_ = dir_ / "c.h5";
};

TEST_F(ReportShapes, ATransposedOrEmptyOrShortDicIsNamedNotReadPast) {
  data::RowMatrixXd transposed = data::RowMatrixXd::Ones(4, 2);  // points x frames
  dic(transposed, transposed, 4);
  auto r = report();
  expect_no_crash(r);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dataset /dic/u_px is 4 x 2 (frames x points), but the grid has "
                                  "4 points"));
  dic(data::RowMatrixXd(0, 4), data::RowMatrixXd(0, 4), 4);
  r = report();
  expect_no_crash(r);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("/dic/u_px is empty"));
  dic(data::RowMatrixXd::Ones(2, 4), data::RowMatrixXd::Ones(1, 4), 4);
  r = report();
  expect_no_crash(r);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dataset /dic/valid is 1 x 4, /dic/u_px 2 x 4"));
}

TEST_F(ReportShapes, AWrongTypeIsNamed) {
  data::update_case_file(out_, "/dic", [](data::GroupWriter& g) {
    g.write_strings("u_px", {"1", "2"});
    g.write("x_px", std::vector<double>{1, 2}, "px");
  });
  const auto r = report();
  expect_no_crash(r);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dataset /dic/"));
  EXPECT_THAT(r.output, Not(HasSubstr("unknown type")));
}

TEST_F(ReportShapes, AShortTwoDOrAllNanStressIsReportedNotPlotted) {
  const auto pulses = [&](const std::function<void(data::GroupWriter&)>& stress) {
    data::update_case_file(out_, "/experiment/pulses", [&](data::GroupWriter& g) {
      const std::vector<double> t = {0.0, 1e-6, 2e-6, 3e-6}, z = {0.0, 1e-4, 2e-4, 1e-4};
      g.write("time_s", t, "s");
      for (const char* n :
           {"eps_i", "eps_r", "eps_t", "strain", "strain_rate_per_s", "equilibrium"}) {
        g.write(n, z, "1");
      }
      stress(g);
      for (const char* a :
           {"peak_stress_Pa", "strain_at_peak", "mean_strain_rate_per_s", "mean_abs_equilibrium"}) {
        g.set_attribute(a, 1.0);
      }
    });
  };
  const std::vector<std::pair<std::function<void(data::GroupWriter&)>, std::string>> cases = {
      {[](data::GroupWriter& g) {
         g.write("stress_Pa", std::vector<double>{1e6, 2e6}, "Pa");
       },
       "stress_Pa has 2 samples, time_s 4"},
      {[](data::GroupWriter& g) {
         g.write("stress_Pa", data::RowMatrixXd(data::RowMatrixXd::Ones(2, 2)), "Pa");
       },
       "stress_Pa is 2-D"},
      {[](data::GroupWriter& g) {
         g.write("stress_Pa", std::vector<double>(4, std::nan("")), "Pa");
       },
       "stress_Pa holds no finite value"}};
  for (const auto& [write, why] : cases) {
    pulses(write);
    const auto r = report();
    expect_no_crash(r);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("report: missing /experiment/pulses is not usable"));
    EXPECT_THAT(r.output, HasSubstr(why));
  }
}

}  // namespace
}  // namespace kolsky::pipelines
