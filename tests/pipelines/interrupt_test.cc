// Ctrl-C end to end: the real `kolsky` binary is started as a child with stderr on a pipe; once
// its first progress line arrives it gets SIGINT. It must exit with status 130 and leave a case
// file that opens, says it was interrupted, and holds only what was computed before the signal.
// Synchronisation is by the child's own output (no sleeps); timeouts are generous because five
// builds may share the two cores.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"
#include "kolsky/data/scenario.h"
#include "kolsky/dic/speckle.h"
#include "test_support.h"

extern char** environ;

namespace kolsky {
namespace {

namespace fs = std::filesystem;

constexpr int kInterruptedStatus = 130;      // 128 + SIGINT
constexpr double kTimeoutS = 600.0;          // whole child run, loaded machine
constexpr double kFrameTimeSlackS = 1e-9;    // frames are taken at the nearest step to
                                             // their time; the reached time is a step's
constexpr double kShiftTolerancePx = 0.05;   // DIC of a pure translation, 8-bit speckle
constexpr double kSimulatedEndUs = 20000.0;  // far beyond what runs before Ctrl-C arrives
constexpr int kDicFrames = 40;               // far more than are done before Ctrl-C arrives

struct ChildRun {
  int status = -1;          // waitpid status
  std::string stderr_text;  // everything the child wrote to stderr
  bool signalled = false;   // SIGINT was sent after a progress line
  bool timed_out = false;
};

// Runs KOLSKY_BINARY with `args`, stdout to `stdout_file`; sends SIGINT once a stderr line
// matches `progress_line`, then reads stderr to its end and waits for the child.
ChildRun run_and_interrupt(const std::vector<std::string>& args, const fs::path& stdout_file,
                           const std::regex& progress_line) {
  ChildRun run;
  int fds[2];
  if (::pipe(fds) != 0) ADD_FAILURE() << "pipe failed";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  std::vector<std::string> argv_s = {KOLSKY_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, KOLSKY_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (spawned != 0) {
    ADD_FAILURE() << "posix_spawn of " << KOLSKY_BINARY << " failed";
    ::close(fds[0]);
    return run;
  }
  const auto start = std::chrono::steady_clock::now();
  std::string pending;
  char buffer[4096];
  while (true) {
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited > kTimeoutS) {
      run.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, 1000);
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n <= 0) break;  // end of file: the child closed stderr (it exited)
    run.stderr_text.append(buffer, static_cast<std::size_t>(n));
    pending.append(buffer, static_cast<std::size_t>(n));
    std::size_t eol;
    while ((eol = pending.find_first_of("\n\r")) != std::string::npos) {
      const std::string line = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      if (!run.signalled && std::regex_search(line, progress_line)) {
        ::kill(pid, SIGINT);
        run.signalled = true;
      }
    }
  }
  ::close(fds[0]);
  ::waitpid(pid, &run.status, 0);
  return run;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

bool no_temporary_files(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return false;
  }
  return true;
}

TEST(InterruptSimulate, CtrlCWritesTheFramesSoFarMarkedAndExits130) {
  testing::ScratchDir dir("interrupt-simulate");
  const fs::path case_file = dir / "case.h5";
  const ChildRun run = run_and_interrupt(
      {"simulate", (testing::scenario_dir() / "study" / "granite-disc.toml").string(), "--out",
       case_file.string(), "--element-size-mm", "2", "--end-time-us",
       std::to_string(kSimulatedEndUs), "--threads", "1"},
      dir / "stdout.txt", std::regex(R"(^simulate: [0-9.]+ % )"));
  ASSERT_FALSE(run.timed_out) << run.stderr_text;
  ASSERT_TRUE(run.signalled) << "no progress line seen:\n" << run.stderr_text;
  ASSERT_TRUE(WIFEXITED(run.status)) << run.stderr_text;
  EXPECT_EQ(WEXITSTATUS(run.status), kInterruptedStatus) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("kolsky: interrupted:"), std::string::npos) << run.stderr_text;

  const data::CaseReader reader(case_file);
  EXPECT_EQ(reader.attribute_string("/simulation", "termination"), "interrupted");
  EXPECT_EQ(reader.attribute_string("/simulation", "message").rfind("interrupted", 0), 0u)
      << reader.attribute_string("/simulation", "message");
  const double reached_s = reader.attribute_double("/simulation", "end_time_s");
  EXPECT_GT(reached_s, 0.0);
  EXPECT_LT(reached_s, kSimulatedEndUs * 1e-6);
  const auto requested = reader.read_vector("/simulation/frames/time");
  const auto sampled = reader.read_vector("/simulation/frames/sample_time");
  ASSERT_EQ(requested.size(), sampled.size());
  for (double t : sampled) EXPECT_LE(t, reached_s + kFrameTimeSlackS);
  // Every frame due before the time reached is there (the camera's times, from /setup).
  const auto due = data::output_times_s(data::read_setup(reader));
  const auto due_before = std::count_if(
      due.begin(), due.end(), [&](double t) { return t <= reached_s - kFrameTimeSlackS; });
  EXPECT_GE(static_cast<long>(requested.size()), static_cast<long>(due_before));
  EXPECT_LT(requested.size(), due.size());
  // The platen history stops at the time reached too.
  const auto platen_time = reader.read_vector("/simulation/platens/time");
  ASSERT_FALSE(platen_time.empty());
  EXPECT_LE(platen_time.back(), reached_s + kFrameTimeSlackS);
  EXPECT_TRUE(no_temporary_files(dir.path()));
}

TEST(InterruptDic, CtrlCBetweenFramesWritesTheFramesDoneMarkedAndExits130) {
  testing::ScratchDir dir("interrupt-dic");
  // A speckle pair made here: the deformed frame is the pattern moved by a known translation.
  constexpr double kShiftU = 0.5, kShiftV = -0.25;
  dic::SpeckleOptions speckle;
  speckle.x_max_px = speckle.y_max_px = 400;
  speckle.seed = 7;
  const dic::SpecklePattern pattern(speckle);
  dic::RenderOptions render;
  render.width_px = render.height_px = 320;
  render.supersampling = 3;
  const fs::path reference = dir / "reference.tif", moved = dir / "moved.tif";
  ASSERT_TRUE(cv::imwrite(reference.string(), dic::render_speckle(pattern, render)));
  ASSERT_TRUE(cv::imwrite(
      moved.string(),
      dic::render_speckle(pattern, render, dic::fields::translation(kShiftU, kShiftV))));
  std::vector<std::string> args = {"dic", "--reference", reference.string(), "--frames"};
  for (int k = 0; k < kDicFrames; ++k) args.push_back(moved.string());
  for (const char* a : {"--threads", "1", "--out"}) args.emplace_back(a);
  args.push_back((dir / "case.h5").string());
  const ChildRun run =
      run_and_interrupt(args, dir / "stdout.txt", std::regex(R"(^dic: [0-9.]+ % )"));
  ASSERT_FALSE(run.timed_out) << run.stderr_text;
  ASSERT_TRUE(run.signalled) << "no progress line seen:\n" << run.stderr_text;
  ASSERT_TRUE(WIFEXITED(run.status)) << run.stderr_text;
  EXPECT_EQ(WEXITSTATUS(run.status), kInterruptedStatus) << run.stderr_text;

  const data::CaseReader reader(dir / "case.h5");
  EXPECT_EQ(reader.attribute_string("/dic", "termination"), "interrupted");
  EXPECT_EQ(reader.attribute_int("/dic", "frames_requested"), kDicFrames);
  const auto camera_frame = reader.read_int_vector("/dic/camera_frame");
  ASSERT_GE(camera_frame.size(), 1u);
  EXPECT_LT(camera_frame.size(), static_cast<std::size_t>(kDicFrames));
  const data::RowMatrixXd u = reader.read_matrix("/dic/u_px");
  const data::RowMatrixXd v = reader.read_matrix("/dic/v_px");
  const data::RowMatrixXi valid = reader.read_int_matrix("/dic/valid");
  ASSERT_EQ(u.rows(), static_cast<Eigen::Index>(camera_frame.size()));
  ASSERT_EQ(valid.rows(), u.rows());
  // Each frame done is a whole frame: its per-frame group exists and its median displacement is
  // the translation the frame was rendered with.
  for (Eigen::Index f = 0; f < u.rows(); ++f) {
    EXPECT_TRUE(reader.exists("/dic/frames/" + std::string(4 - std::to_string(f + 1).size(), '0') +
                              std::to_string(f + 1)));
    std::vector<double> us, vs;
    for (Eigen::Index k = 0; k < u.cols(); ++k) {
      if (valid(f, k) == 0) continue;
      us.push_back(u(f, k));
      vs.push_back(v(f, k));
    }
    ASSERT_FALSE(us.empty());
    EXPECT_NEAR(median(us), kShiftU, kShiftTolerancePx);
    EXPECT_NEAR(median(vs), kShiftV, kShiftTolerancePx);
  }
  EXPECT_TRUE(no_temporary_files(dir.path()));
}

TEST(InterruptStudy, CtrlCKeepsTheRunningSceneAsAnInterruptedRowAndStartsNoOther) {
  testing::ScratchDir dir("interrupt-study");
  const ChildRun run = run_and_interrupt(
      {"study", "--scene", "specimen-III-100MPa", "--scene", "specimen-I-100MPa", "--jobs", "1",
       "--element-size-mm", "3", "--end-time-us", std::to_string(kSimulatedEndUs), "--out",
       (dir / "out").string()},
      dir / "stdout.txt", std::regex(R"(^study: specimen-III-100MPa: [0-9.]+ % )"));
  ASSERT_FALSE(run.timed_out) << run.stderr_text;
  ASSERT_TRUE(run.signalled) << "no progress line seen:\n" << run.stderr_text;
  ASSERT_TRUE(WIFEXITED(run.status)) << run.stderr_text;
  EXPECT_EQ(WEXITSTATUS(run.status), kInterruptedStatus) << run.stderr_text;
  const std::string csv = testing::read_text_file(dir / "out" / "summary.csv");
  std::vector<std::string> rows;
  for (std::size_t start = 0, eol; (eol = csv.find('\n', start)) != std::string::npos;
       start = eol + 1) {
    rows.push_back(csv.substr(start, eol - start));
  }
  ASSERT_EQ(rows.size(), 2u) << csv;  // the header and the interrupted scene only
  EXPECT_EQ(rows[1].rfind("specimen-III-100MPa,interrupted,", 0), 0u) << rows[1];
}

TEST(InterruptSynth, CtrlCDuringTheTruthRunWritesNoCaseFile) {
  testing::ScratchDir dir("interrupt-synth");
  const ChildRun run = run_and_interrupt(
      {"synth", (testing::scenario_dir() / "study" / "specimen-III-100MPa.toml").string(), "--out",
       (dir / "case.h5").string(), "--frames", (dir / "frames").string(), "--truth",
       (dir / "truth.h5").string(), "--element-size-mm", "3", "--end-time-us",
       std::to_string(kSimulatedEndUs)},
      dir / "stdout.txt", std::regex(R"(^synth: simulation: [0-9.]+ % )"));
  ASSERT_FALSE(run.timed_out) << run.stderr_text;
  ASSERT_TRUE(run.signalled) << "no progress line seen:\n" << run.stderr_text;
  ASSERT_TRUE(WIFEXITED(run.status)) << run.stderr_text;
  EXPECT_EQ(WEXITSTATUS(run.status), kInterruptedStatus) << run.stderr_text;
  // A synthetic experiment of a run that did not finish is not one: nothing is written.
  EXPECT_FALSE(fs::exists(dir / "case.h5"));
  EXPECT_FALSE(fs::exists(dir / "truth.h5"));
  EXPECT_TRUE(no_temporary_files(dir.path()));
}

}  // namespace
}  // namespace kolsky
