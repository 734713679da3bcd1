#pragma once
// Progress and interruption of the long stages of `kolsky` (docs/architecture.md, "Progress and
// interruption"): simulate, dic, synth, study, tradeoff, calibrate, demo.
//
// ProgressReporter prints, for one stage, the fraction done, the elapsed time and an estimate of
// the time left (linear extrapolation: left = elapsed * (total - done) / done). On a terminal it
// rewrites one line ('\r', at most every terminal_interval_s); elsewhere (a pipe, a CI log) it
// prints plain lines, only when the fraction passes the next plain_fraction_step or
// plain_interval_s has gone by, so logs stay short. Clock and stream are injectable for tests.
//
// InterruptGuard turns the first Ctrl-C (SIGINT) into a flag that Options structs take as
// `const std::atomic<bool>* interrupt` and check between units of work; a second Ctrl-C ends the
// process at once (the default disposition is back in place after the first). A command stopped
// this way writes what it finished (marked as interrupted) and exits with status 130
// (kInterruptedExitStatus, 128 + SIGINT, what a shell reports for a process killed by Ctrl-C).
#include <atomic>
#include <functional>
#include <iosfwd>
#include <string>

namespace kolsky::pipelines {

inline constexpr int kInterruptedExitStatus = 130;

enum class ProgressStyle {
  automatic,  // terminal when the stream is std::cerr and stderr is a terminal, else plain
  terminal,   // one line rewritten in place
  plain,      // whole lines, rate-limited
};

struct ProgressOptions {
  std::string stage;  // printed first: "simulate", "dic", ...
  // What done/total count, printed after the fraction ("us", "frames"); empty: not printed.
  std::string unit;
  double unit_scale = 1.0;  // done and total are multiplied by this for printing (1e6: s -> us)
  ProgressStyle style = ProgressStyle::automatic;
  std::ostream* stream = nullptr;     // nullptr: std::cerr
  double terminal_interval_s = 0.25;  // at most four rewrites a second
  double plain_fraction_step = 0.1;   // a plain line every 10 % ...
  double plain_interval_s = 30.0;     // ... or every 30 s, whichever comes first
  // No estimate of the time left before this much time has gone by (the rate of the first
  // instants, set-up included, says little).
  double min_elapsed_for_estimate_s = 1.0;
  // Monotonic seconds; empty: std::chrono::steady_clock.
  std::function<double()> clock;

  bool validate(std::string* error) const;
};

class ProgressReporter {
 public:
  // Throws data::InputError when the options do not validate. The elapsed time counts from
  // construction.
  explicit ProgressReporter(ProgressOptions options);
  // Ends an open terminal line with a newline.
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // done of total units (total > 0; done is clamped to [0, total]). Prints when due (the first
  // call always prints); `detail` is appended to the line. Returns whether it printed.
  bool update(double done, double total, const std::string& detail = "");
  // Prints `message` with the elapsed time as a whole line, always (ending a terminal line).
  void finish(const std::string& message);

  double elapsed_s() const;
  bool terminal() const { return terminal_; }
  int lines_printed() const { return printed_; }

 private:
  std::string format_line(double done, double total, const std::string& detail) const;

  ProgressOptions options_;
  std::ostream* out_ = nullptr;
  bool terminal_ = false;
  double start_s_ = 0.0;
  double last_print_s_ = 0.0;
  double last_fraction_ = 0.0;
  int printed_ = 0;
  bool line_open_ = false;  // terminal: a line without its newline is on screen
  std::size_t last_width_ = 0;
};

// Estimated seconds left after `elapsed_s` for `done` of `total` units, assuming the rate so far;
// negative (unknown) when nothing is done yet.
double estimated_time_left_s(double elapsed_s, double done, double total);
// "0.4 s", "12 s", "3 min 05 s", "1 h 02 min".
std::string format_duration(double seconds);

// RAII: installs a SIGINT handler that sets the flag and restores the default disposition (so a
// second Ctrl-C ends the process); the destructor puts back the disposition found at
// construction. The flag is one static inside progress.cc (a process has one SIGINT disposition);
// guards may nest (an inner guard shares the flag and does not clear it). Construct and destroy
// on the main thread.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // For Options::interrupt; valid while the guard lives.
  const std::atomic<bool>* flag() const;
  bool interrupted() const;

 private:
  struct Saved;
  Saved* saved_ = nullptr;
};

// Prints "kolsky: interrupted: MESSAGE" to stderr, flushes both streams and ends the process with
// kInterruptedExitStatus. For a command that has written what it finished.
[[noreturn]] void exit_interrupted(const std::string& message);

}  // namespace kolsky::pipelines
