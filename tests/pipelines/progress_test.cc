// Progress reporter (ETA arithmetic, terminal and plain output, rate limit) and the interrupt
// guard of pipelines/include/kolsky/pipelines/progress.h.
#include "kolsky/pipelines/progress.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <csignal>
#include <sstream>
#include <string>

namespace kolsky::pipelines {
namespace {

// The estimate is a linear extrapolation; its arithmetic is exact up to round-off.
constexpr double kRoundOff = 1e-12;

struct FakeClock {
  double now = 100.0;  // an arbitrary origin: the reporter counts from construction
};

ProgressOptions options_with(FakeClock* clock, std::ostringstream* out, ProgressStyle style) {
  ProgressOptions o;
  o.stage = "simulate";
  o.unit = "us";
  o.unit_scale = 1e6;
  o.style = style;
  o.stream = out;
  o.clock = [clock] { return clock->now; };
  return o;
}

std::size_t count(const std::string& s, char c) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), c));
}

TEST(ProgressEstimate, LinearExtrapolationOfTheRateSoFar) {
  // A quarter done in 10 s: three quarters left at the same rate take 30 s.
  EXPECT_NEAR(estimated_time_left_s(10.0, 0.25, 1.0), 30.0, kRoundOff);
  EXPECT_NEAR(estimated_time_left_s(6.0, 150e-6, 400e-6), 10.0, kRoundOff);
  EXPECT_EQ(estimated_time_left_s(5.0, 400e-6, 400e-6), 0.0);
  EXPECT_LT(estimated_time_left_s(5.0, 0.0, 1.0), 0.0);  // unknown before anything is done
}

TEST(ProgressEstimate, DurationsAreReadable) {
  EXPECT_EQ(format_duration(0.42), "0.4 s");
  EXPECT_EQ(format_duration(12.4), "12 s");
  EXPECT_EQ(format_duration(185.0), "3 min 05 s");
  EXPECT_EQ(format_duration(3720.0), "1 h 02 min");
  EXPECT_EQ(format_duration(-1.0), "?");
}

TEST(ProgressReporter, LineShowsFractionElapsedAndTimeLeftFromTheInjectedClock) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(options_with(&clock, &out, ProgressStyle::plain));
  clock.now += 20.0;
  ASSERT_TRUE(p.update(100e-6, 400e-6));
  // 1/4 in 20 s: 60 s left.
  EXPECT_EQ(out.str(), "simulate: 25.0 % (100 of 400 us), 20 s elapsed, about 1 min 00 s left\n");
  EXPECT_NEAR(p.elapsed_s(), 20.0, kRoundOff);
}

TEST(ProgressReporter, NoEstimateBeforeTheMinimumElapsedTime) {
  FakeClock clock;
  std::ostringstream out;
  ProgressOptions o = options_with(&clock, &out, ProgressStyle::plain);
  o.min_elapsed_for_estimate_s = 1.0;
  ProgressReporter p(o);
  clock.now += 0.5;
  p.update(0.1, 1.0);
  EXPECT_NE(out.str().find("time left unknown"), std::string::npos) << out.str();
  clock.now += 0.5;  // 1 s: 0.2 done, 4 s left
  p.update(0.2, 1.0);
  EXPECT_NE(out.str().find("about 4.0 s left"), std::string::npos) << out.str();
}

TEST(ProgressReporter, PlainOutputIsWholeLinesEveryTenPercent) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(options_with(&clock, &out, ProgressStyle::plain));
  EXPECT_FALSE(p.terminal());
  // 200 updates, 0.5 % and 0.1 s apart (20 s in all: below plain_interval_s).
  for (int k = 1; k <= 200; ++k) {
    clock.now += 0.1;
    p.update(k * 0.005, 1.0);
  }
  // The first update, then 10 %, 20 %, ..., 100 %.
  EXPECT_EQ(p.lines_printed(), 11);
  EXPECT_EQ(count(out.str(), '\n'), 11u);
  EXPECT_EQ(count(out.str(), '\r'), 0u);
  EXPECT_NE(out.str().find("simulate: 10.0 %"), std::string::npos);
  EXPECT_NE(out.str().find("simulate: 100.0 %"), std::string::npos);
  EXPECT_EQ(out.str().find("simulate: 10.5 %"), std::string::npos);
}

TEST(ProgressReporter, PlainOutputAlsoPrintsAfterTheIntervalWithoutProgress) {
  FakeClock clock;
  std::ostringstream out;
  ProgressOptions o = options_with(&clock, &out, ProgressStyle::plain);
  o.plain_interval_s = 30.0;
  ProgressReporter p(o);
  EXPECT_TRUE(p.update(0.01, 1.0));
  clock.now += 29.0;
  EXPECT_FALSE(p.update(0.02, 1.0));
  clock.now += 1.5;  // 30.5 s since the last line
  EXPECT_TRUE(p.update(0.03, 1.0));
  EXPECT_EQ(p.lines_printed(), 2);
}

TEST(ProgressReporter, TerminalRewritesOneLineAtMostFourTimesASecond) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(options_with(&clock, &out, ProgressStyle::terminal));
  EXPECT_TRUE(p.terminal());
  // Updates every 1/16 s (exact in binary) for 1 s: printed at 0, 0.25, 0.5, 0.75 and 1.0 s.
  for (int k = 0; k <= 16; ++k) {
    p.update(k / 32.0, 1.0);
    clock.now += 0.0625;
  }
  EXPECT_EQ(p.lines_printed(), 5);
  EXPECT_EQ(count(out.str(), '\r'), 5u);
  EXPECT_EQ(count(out.str(), '\n'), 0u);  // one line, rewritten
  p.finish("finished");
  EXPECT_EQ(count(out.str(), '\n'), 1u);
  const std::string s = out.str();
  EXPECT_EQ(s.substr(s.rfind('\r') + 1, std::string("simulate: finished (").size()),
            "simulate: finished (");
}

TEST(ProgressReporter, TerminalPadsOverALongerPreviousLine) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(options_with(&clock, &out, ProgressStyle::terminal));
  p.update(0.5, 1.0, "a long detail that makes this line longer");
  const std::size_t first_write = out.str().size();  // '\r' and the line
  clock.now += 1.0;
  p.update(0.6, 1.0);
  // The shorter second line is padded to cover the first exactly.
  EXPECT_EQ(out.str().size() - first_write, first_write);
}

TEST(ProgressReporter, AutomaticStyleOnAStringStreamIsPlain) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(options_with(&clock, &out, ProgressStyle::automatic));
  EXPECT_FALSE(p.terminal());
}

TEST(ProgressReporter, BadOptionsAreRefused) {
  ProgressOptions o;
  std::string error;
  EXPECT_FALSE(o.validate(&error));  // no stage name
  o.stage = "dic";
  EXPECT_TRUE(o.validate(&error));
  o.plain_fraction_step = 0.0;
  EXPECT_FALSE(o.validate(&error));
  EXPECT_NE(error.find("plain_fraction_step"), std::string::npos);
}

bool handler_is(void (*handler)(int)) {
  struct sigaction now {};
  sigaction(SIGINT, nullptr, &now);
  return now.sa_handler == handler;
}

int g_test_handler_calls = 0;
extern "C" void test_handler(int) { ++g_test_handler_calls; }

TEST(InterruptGuard, FirstCtrlCSetsTheFlagAndTheProcessGoesOn) {
  std::signal(SIGINT, test_handler);
  {
    const InterruptGuard guard;
    ASSERT_NE(guard.flag(), nullptr);
    EXPECT_FALSE(guard.interrupted());
    ASSERT_EQ(std::raise(SIGINT), 0);
    EXPECT_TRUE(guard.interrupted());
    EXPECT_TRUE(guard.flag()->load());
    // The second Ctrl-C would end the process: the default disposition is back.
    EXPECT_TRUE(handler_is(SIG_DFL));
  }
  // The disposition found at construction is restored.
  EXPECT_TRUE(handler_is(test_handler));
  EXPECT_EQ(g_test_handler_calls, 0);
  std::signal(SIGINT, SIG_DFL);
}

TEST(InterruptGuard, ANewGuardStartsClearAndANestedOneSharesTheFlag) {
  {
    const InterruptGuard outer;
    EXPECT_FALSE(outer.interrupted());  // the previous test's Ctrl-C does not leak
    ASSERT_EQ(std::raise(SIGINT), 0);
    const InterruptGuard inner;
    EXPECT_TRUE(inner.interrupted());
    EXPECT_EQ(inner.flag(), outer.flag());
  }
  std::signal(SIGINT, SIG_DFL);
}

TEST(InterruptGuardDeathTest, SecondCtrlCEndsTheProcess) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        const InterruptGuard guard;
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "");
}

TEST(InterruptGuardDeathTest, ExitInterruptedEndsWithStatus130) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(exit_interrupted("stopped for the test"), ::testing::ExitedWithCode(130),
              "kolsky: interrupted: stopped for the test");
}

}  // namespace
}  // namespace kolsky::pipelines
