// Case-file transactions (docs/case-file.md "Transactions and the lock"): groups land together,
// the writer's lock, stale temporaries, a partial run beside a finished one, checksums, wrong
// types, a full disk and kills during a write (the fault suite's data-level half; the commands'
// half is tests/pipelines/fault_test.cc).
#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <random>
#include <thread>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"
#include "test_support.h"

namespace kolsky::data {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Kills and concurrent writers tried per run (kept small: CI runs the suite twice).
constexpr int kKillTrials = 12;
constexpr int kConcurrentWriters = 4;

std::vector<double> ramp(std::size_t n, double start) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = start + static_cast<double>(k);
  return v;
}

void write_group(const fs::path& path, const std::string& group, std::size_t n, double start) {
  update_case_file(path, group, [&](GroupWriter& g) { g.write("values", ramp(n, start), "1"); });
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CaseTransaction, GroupsLandTogetherOrNotAtAll) {
  testing::ScratchDir dir("tx-together");
  const auto path = dir / "case.h5";
  {
    CaseTransaction tx(path);
    tx.replace("/setup", [](GroupWriter& g) { g.set_attribute("name", std::string("old")); });
    tx.replace("/simulation", [](GroupWriter& g) { g.write("x", ramp(3, 1.0), "m"); });
    tx.commit();
  }
  const std::string before = testing::read_text_file(path);
  {
    CaseTransaction tx(path);
    tx.replace("/setup", [](GroupWriter& g) { g.set_attribute("name", std::string("new")); });
    tx.replace("/simulation", [](GroupWriter& g) {
      g.write("x", ramp(100000, 5.0), "m");
      throw std::runtime_error("the second group fails");
    });
    EXPECT_THROW(tx.commit(), std::runtime_error);
  }
  EXPECT_EQ(testing::read_text_file(path), before) << "the first group landed alone";
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"case.h5"});
  CaseReader r(path);
  EXPECT_EQ(r.attribute_string("/setup", "name"), "old");
}

TEST(CaseTransaction, ASecondWriterWaitsOrFailsNamingTheHolder) {
  testing::ScratchDir dir("tx-lock");
  const auto path = dir / "case.h5";
  write_group(path, "/dic", 10, 0.0);
  auto first = std::make_unique<CaseTransaction>(path);
  first->replace("/experiment/a", [](GroupWriter& g) { g.write("v", ramp(4, 1.0), "1"); });

  CaseWriteOptions no_wait;
  no_wait.lock_wait_s = 0.0;
  try {
    CaseTransaction second(path, no_wait);
    FAIL() << "a second writer got the lock";
  } catch (const CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("process " + std::to_string(::getpid())));
    EXPECT_THAT(e.what(), HasSubstr("case.h5.lock"));
  }
  CaseWriteOptions short_wait;
  short_wait.lock_wait_s = 0.2;
  EXPECT_THROW(CaseTransaction(path, short_wait), CaseFileError);

  // A waiting writer says so once, then writes after the first commits: both groups survive.
  std::vector<std::string> notices;
  CaseWriteOptions waiting;
  waiting.notice = [&](const std::string& line) { notices.push_back(line); };
  std::thread second([&] {
    CaseTransaction tx(path, waiting);
    tx.replace("/experiment/b", [](GroupWriter& g) { g.write("v", ramp(4, 2.0), "1"); });
    tx.commit();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  first->commit();
  first.reset();
  second.join();
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_THAT(notices[0], HasSubstr("waiting for process"));
  CaseReader r(path);
  EXPECT_EQ(r.read_vector("/experiment/a/v"), ramp(4, 1.0));
  EXPECT_EQ(r.read_vector("/experiment/b/v"), ramp(4, 2.0));
  EXPECT_EQ(r.read_vector("/dic/values"), ramp(10, 0.0));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"case.h5"}) << "lock file left";
}

// Writers in separate processes at once, each its own group: none is lost (without the lock the
// last rename wins and the others' groups vanish).
TEST(CaseTransaction, ConcurrentWritersLoseNoGroup) {
  testing::ScratchDir dir("tx-concurrent");
  const auto path = dir / "case.h5";
  write_group(path, "/dic", 200000, 0.0);
  std::vector<pid_t> children;
  for (int w = 0; w < kConcurrentWriters; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int status = 0;
      try {
        write_group(path, "/experiment/w" + std::to_string(w), 50000, 1000.0 * w);
      } catch (...) {
        status = 1;
      }
      ::_exit(status);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  CaseReader r(path);
  EXPECT_EQ(r.read_vector("/dic/values"), ramp(200000, 0.0));
  for (int w = 0; w < kConcurrentWriters; ++w) {
    EXPECT_EQ(r.read_vector("/experiment/w" + std::to_string(w) + "/values"),
              ramp(50000, 1000.0 * w))
        << "writer " << w << "'s group was lost";
  }
}

// SIGKILL at random moments of a write: the case file is always the old one or the new one,
// whole (checked by content), and the next writer removes the stale temporary and says so.
TEST(CaseTransaction, AKillAtAnyPointLeavesTheOldOrTheNewFile) {
  testing::ScratchDir dir("tx-kill");
  const auto path = dir / "case.h5";
  write_group(path, "/simulation", 300000, 0.0);
  // One write timed whole; the kills land anywhere from its start to a little past its end.
  const auto t0 = std::chrono::steady_clock::now();
  write_group(path, "/simulation", 300000, 0.0);
  const int whole_us = static_cast<int>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
          .count());
  std::mt19937 rng(27);
  std::uniform_int_distribution<int> delay_us(0, whole_us + whole_us / 5);
  int old_seen = 0, new_seen = 0;
  for (int trial = 0; trial < kKillTrials; ++trial) {
    const double start = 1.0 + trial;
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        CaseTransaction tx(path);
        tx.replace("/setup", [&](GroupWriter& g) { g.write("trial", ramp(1, start), "1"); });
        tx.replace("/simulation",
                   [&](GroupWriter& g) { g.write("values", ramp(300000, start), "1"); });
        tx.commit();
      } catch (...) {
        ::_exit(1);
      }
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    // The writer's own child (pdeathsig) may still be dying; give it a moment.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    CaseReader r(path);
    const auto values = r.read_vector("/simulation/values");
    ASSERT_EQ(values.size(), 300000u);
    if (r.exists("/setup/trial") && r.read_vector("/setup/trial")[0] == start) {
      EXPECT_EQ(values, ramp(300000, start)) << "new /setup over another /simulation";
      ++new_seen;
    } else {
      EXPECT_EQ(values[0], values[1] - 1.0);
      EXPECT_NE(values[0], start) << "new /simulation without its /setup";
      ++old_seen;
    }
  }
  EXPECT_EQ(old_seen + new_seen, kKillTrials);
  // The next writer removes what the killed ones left and names it.
  {
    CaseTransaction tx(path);
    tx.replace("/dic", [](GroupWriter& g) { g.write("v", ramp(2, 0.0), "1"); });
    tx.commit();
  }
  for (const auto& name : entries(dir.path())) {
    EXPECT_TRUE(name == "case.h5") << name << " left beside the case file";
  }
  std::cout << "kills: " << kKillTrials << " over a " << whole_us << " us write (old file "
            << old_seen << ", new file " << new_seen << ", mixed or damaged 0)\n";
}

TEST(CaseTransaction, AStaleTemporaryIsRemovedAndReported) {
  testing::ScratchDir dir("tx-stale");
  const auto path = dir / "case.h5";
  write_group(path, "/dic", 10, 0.0);
  testing::write_text_file(dir / "case.h5.tmp-999999-3", std::string(1000, 'x'));
  testing::write_text_file(dir / "case.h5.tmp-notes", "not ours");
  std::vector<std::string> notices;
  CaseWriteOptions o;
  o.notice = [&](const std::string& line) { notices.push_back(line); };
  CaseTransaction tx(path, o);
  ASSERT_EQ(tx.notices().size(), 1u);
  EXPECT_THAT(tx.notices()[0], HasSubstr("case.h5.tmp-999999-3 (1000 bytes)"));
  EXPECT_EQ(notices, tx.notices());
  EXPECT_FALSE(fs::exists(dir / "case.h5.tmp-999999-3"));
  EXPECT_TRUE(fs::exists(dir / "case.h5.tmp-notes")) << "a file not named NAME.tmp-PID-N";
}

TEST(CaseTransaction, AnInterruptedRunNeverReplacesAFinishedOne) {
  testing::ScratchDir dir("tx-partial");
  const auto path = dir / "case.h5";
  update_case_file(path, "/dic", [](GroupWriter& g) {
    g.set_attribute("termination", std::string("finished"));
    g.write("u_px", ramp(5, 0.0), "px");
  });
  const std::string before = testing::read_text_file(path);
  CaseWriteOptions partial;
  partial.partial = true;
  CommitResult done;
  {
    CaseTransaction tx(path, partial);
    tx.replace("/dic", [](GroupWriter& g) {
      g.set_attribute("termination", std::string("interrupted"));
      g.write("u_px", ramp(2, 9.0), "px");
    });
    done = tx.commit();
  }
  EXPECT_TRUE(done.kept_finished);
  EXPECT_EQ(done.written_to, dir / "case.interrupted.h5");
  EXPECT_THAT(done.message, HasSubstr("already holds a finished /dic"));
  EXPECT_EQ(testing::read_text_file(path), before);
  EXPECT_EQ(CaseReader(done.written_to).read_vector("/dic/u_px"), ramp(2, 9.0));

  // A partial run over a partial one, or over another group, replaces it as usual.
  CaseTransaction other(path, partial);
  other.replace("/simulation",
                [](GroupWriter& g) { g.set_attribute("termination", std::string("interrupted")); });
  EXPECT_EQ(other.commit().written_to, path);
}

// Byte offset of `needle` in the file, or npos.
std::size_t find_bytes(const fs::path& path, const std::string& needle) {
  return testing::read_text_file(path).find(needle);
}

TEST(CaseTransaction, AFlippedByteIsFoundByTheChecksumAndNamed) {
  testing::ScratchDir dir("tx-checksum");
  const auto path = dir / "case.h5";
  std::vector<double> values = ramp(4096, 0.5);
  update_case_file(path, "/experiment/pulses", [&](GroupWriter& g) {
    g.write("stress_Pa", values, "Pa");
    g.write("strain", ramp(8, 0.0), "1");
  });
  std::string pattern(reinterpret_cast<const char*>(&values[1000]), 8 * sizeof(double));
  const std::size_t at = find_bytes(path, pattern);
  ASSERT_NE(at, std::string::npos);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(at + 3));
    char c = 0;
    f.read(&c, 1);
    f.seekp(static_cast<std::streamoff>(at + 3));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  CaseReader r(path);
  EXPECT_EQ(r.read_vector("/experiment/pulses/strain"), ramp(8, 0.0)) << "other data readable";
  try {
    r.read_vector("/experiment/pulses/stress_Pa");
    FAIL() << "a damaged dataset was read";
  } catch (const CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/experiment/pulses/stress_Pa"));
    EXPECT_THAT(e.what(), HasSubstr("Fletcher32"));
  }
}

TEST(CaseTransaction, AWrongTypeOrRankNamesTheDataset) {
  testing::ScratchDir dir("tx-dtype");
  const auto path = dir / "case.h5";
  update_case_file(path, "/dic", [](GroupWriter& g) {
    g.write_strings("u_px", {"a", "b"});
    g.write("x_px", ramp(3, 0.0), "px");
  });
  CaseReader r(path);
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { r.read_vector("/dic/u_px"); }, [&] { r.read_matrix("/dic/u_px"); },
           [&] { r.read_int_vector("/dic/u_px"); }}) {
    try {
      read();
      FAIL() << "text read as numbers";
    } catch (const CaseFileError& e) {
      EXPECT_THAT(e.what(), HasSubstr("dataset /dic/u_px holds text, not numbers"));
    }
  }
  EXPECT_THROW(r.read_matrix("/dic/x_px"), CaseFileError);
  try {
    r.read_strings("/dic/x_px");
    FAIL() << "numbers read as text";
  } catch (const CaseFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dic/x_px holds floating-point numbers"));
  }
  EXPECT_EQ(r.shape("/dic/x_px"), (std::vector<std::uint64_t>{3}));
}

// A write that does not fit: the error is a CaseFileError (not a crash), the earlier file is
// untouched and nothing is left beside it. On a small tmpfs when the test may mount one, else
// under a file-size limit (RLIMIT_FSIZE) in a child process.
TEST(CaseTransaction, AFullDiskIsAnErrorAndTheEarlierFileIsUntouched) {
  testing::ScratchMount disk("tx-full", 2u << 20);
  testing::ScratchDir fallback("tx-full-limit");
  const fs::path dir = disk.mounted() ? disk.path() : fallback.path();
  const auto path = dir / "case.h5";
  write_group(path, "/dic", 20000, 0.0);  // 160 kB
  const std::string before = testing::read_text_file(path);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (!disk.mounted()) {
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{1u << 20, 1u << 20};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    try {
      write_group(path, "/simulation", 1000000, 1.0);  // 8 MB
    } catch (const CaseFileError& e) {
      const bool named = std::strstr(e.what(), "case.h5") != nullptr &&
                         std::strstr(e.what(), "is unchanged") != nullptr;
      ::_exit(named ? 0 : 2);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(4);  // it fitted
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the writer crashed (signal " << WTERMSIG(status) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0) << (disk.mounted() ? "tmpfs" : disk.why());
  EXPECT_EQ(testing::read_text_file(path), before);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"case.h5"});
}

TEST(AtomicFile, AFailedWriteLeavesTheEarlierFile) {
  testing::ScratchMount disk("atomic-full", 1u << 20);
  if (!disk.mounted()) GTEST_SKIP() << disk.why() << " (the case-file test covers RLIMIT_FSIZE)";
  const auto path = disk / "out.csv";
  write_file_atomically(path, "a,b\n1,2\n");
  try {
    write_file_atomically(path, std::string(3u << 20, 'x'));
    FAIL() << "3 MB fitted in 1 MB";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
  }
  EXPECT_EQ(testing::read_text_file(path), "a,b\n1,2\n");
  EXPECT_EQ(entries(disk.path()), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, OutputPathsAreCheckedBeforeTheWork) {
  testing::ScratchDir dir("atomic-checks");
  EXPECT_THROW(check_output_path(dir / "missing" / "c.h5", "--out"), InputError);
  EXPECT_THROW(check_output_path(dir.path(), "--out"), InputError);
  EXPECT_NO_THROW(check_output_path(dir / "c.h5", "--out"));
  EXPECT_NO_THROW(check_output_folder(dir / "new" / "deeper", "--out"));
  testing::write_text_file(dir / "input.toml", "name = 'x'\n");
  fs::create_symlink(dir / "input.toml", dir / "link.csv");
  try {
    check_not_an_input(dir / "link.csv", "--gauges-csv", {{dir / "input.toml", "the scenario"}});
    FAIL() << "an output naming the input (by a link) was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--gauges-csv"));
    EXPECT_THAT(e.what(), HasSubstr("the scenario"));
  }
  testing::ScratchMount ro("atomic-ro", 1u << 20);
  if (ro.mounted() && ro.make_read_only()) {
    try {
      check_output_path(ro / "c.h5", "--out");
      FAIL() << "a read-only folder was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("not writable"));
    }
  }
}

}  // namespace
}  // namespace kolsky::data
