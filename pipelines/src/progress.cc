#include "kolsky/pipelines/progress.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "kolsky/data/error.h"

namespace kolsky::pipelines {
namespace {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// The one SIGINT flag of the process (see InterruptGuard in progress.h). Lock-free, so setting it
// from the handler is async-signal-safe.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
int g_guard_depth = 0;  // guards alive (main thread only)

extern "C" void kolsky_pipelines_on_sigint(int) {
  g_interrupted.store(true);
  // The second Ctrl-C gets the default action: the process ends at once. signal() is
  // async-signal-safe (POSIX.1-2008, signal-safety(7)).
  ::signal(SIGINT, SIG_DFL);
}

}  // namespace

bool ProgressOptions::validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (stage.empty()) return fail("progress: the stage name is empty");
  if (!(unit_scale > 0.0) || !std::isfinite(unit_scale))
    return fail("progress: unit_scale must be positive");
  if (!(terminal_interval_s >= 0.0)) return fail("progress: terminal_interval_s must be >= 0");
  if (!(plain_fraction_step > 0.0 && plain_fraction_step <= 1.0))
    return fail("progress: plain_fraction_step must lie in (0, 1]");
  if (!(plain_interval_s > 0.0)) return fail("progress: plain_interval_s must be positive");
  if (!(min_elapsed_for_estimate_s >= 0.0))
    return fail("progress: min_elapsed_for_estimate_s must be >= 0");
  return true;
}

double estimated_time_left_s(double elapsed_s, double done, double total) {
  if (!(done > 0.0) || !(total > 0.0)) return -1.0;
  if (done >= total) return 0.0;
  return elapsed_s * (total - done) / done;
}

std::string format_duration(double s) {
  if (!(s >= 0.0) || !std::isfinite(s)) return "?";
  if (s < 10.0) return fixed(s, 1) + " s";
  if (s < 60.0) return fixed(std::round(s), 0) + " s";
  const long total = std::lround(s);
  char buffer[64];
  if (total < 3600) {
    std::snprintf(buffer, sizeof buffer, "%ld min %02ld s", total / 60, total % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ld h %02ld min", total / 3600, (total % 3600) / 60);
  }
  return buffer;
}

ProgressReporter::ProgressReporter(ProgressOptions options) : options_(std::move(options)) {
  std::string error;
  if (!options_.validate(&error)) throw data::InputError(error);
  if (!options_.clock) options_.clock = steady_seconds;
  out_ = options_.stream ? options_.stream : &std::cerr;
  switch (options_.style) {
    case ProgressStyle::terminal:
      terminal_ = true;
      break;
    case ProgressStyle::plain:
      terminal_ = false;
      break;
    case ProgressStyle::automatic:
      terminal_ = out_ == &std::cerr && ::isatty(STDERR_FILENO) == 1;
      break;
  }
  start_s_ = options_.clock();
}

ProgressReporter::~ProgressReporter() {
  if (line_open_) {
    *out_ << '\n';
    out_->flush();
  }
}

double ProgressReporter::elapsed_s() const { return options_.clock() - start_s_; }

std::string ProgressReporter::format_line(double done, double total,
                                          const std::string& detail) const {
  const double elapsed = elapsed_s();
  std::string line = options_.stage + ": " + fixed(100.0 * done / total, 1) + " %";
  if (!options_.unit.empty()) {
    const double d = done * options_.unit_scale, t = total * options_.unit_scale;
    const int decimals = t >= 100.0 || std::floor(t) == t ? 0 : 1;
    line += " (" + fixed(d, decimals) + " of " + fixed(t, decimals) + " " + options_.unit + ")";
  }
  line += ", " + format_duration(elapsed) + " elapsed";
  const double left = elapsed >= options_.min_elapsed_for_estimate_s
                          ? estimated_time_left_s(elapsed, done, total)
                          : -1.0;
  line += left >= 0.0 ? ", about " + format_duration(left) + " left" : ", time left unknown";
  if (!detail.empty()) line += "; " + detail;
  return line;
}

bool ProgressReporter::update(double done, double total, const std::string& detail) {
  if (!(total > 0.0)) return false;
  done = std::clamp(done, 0.0, total);
  const double now = options_.clock();
  const double fraction = done / total;
  if (printed_ > 0) {
    const double since = now - last_print_s_;
    if (terminal_) {
      if (since < options_.terminal_interval_s) return false;
    } else {
      // The next multiple of the step above the last printed fraction.
      const double step = options_.plain_fraction_step;
      const double next = (std::floor(last_fraction_ / step + 1e-9) + 1.0) * step;
      if (fraction + 1e-12 < next && since < options_.plain_interval_s) return false;
    }
  }
  const std::string line = format_line(done, total, detail);
  if (terminal_) {
    // Rewrite in place; pad with blanks over a longer previous line.
    *out_ << '\r' << line;
    if (line.size() < last_width_) *out_ << std::string(last_width_ - line.size(), ' ');
    last_width_ = line.size();
    line_open_ = true;
  } else {
    *out_ << line << '\n';
  }
  out_->flush();
  last_print_s_ = now;
  last_fraction_ = fraction;
  ++printed_;
  return true;
}

void ProgressReporter::finish(const std::string& message) {
  const std::string line =
      options_.stage + ": " + message + " (" + format_duration(elapsed_s()) + ")";
  if (terminal_ && line_open_) {
    *out_ << '\r' << line;
    if (line.size() < last_width_) *out_ << std::string(last_width_ - line.size(), ' ');
    *out_ << '\n';
  } else {
    *out_ << line << '\n';
  }
  out_->flush();
  line_open_ = false;
  last_width_ = 0;
}

struct InterruptGuard::Saved {
  struct sigaction previous {};
  bool installed = false;
};

InterruptGuard::InterruptGuard() : saved_(new Saved) {
  if (g_guard_depth++ == 0) g_interrupted.store(false);
  struct sigaction action {};
  action.sa_handler = kolsky_pipelines_on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and waits resume; the flag is checked between units
  saved_->installed = ::sigaction(SIGINT, &action, &saved_->previous) == 0;
}

InterruptGuard::~InterruptGuard() {
  if (saved_->installed) ::sigaction(SIGINT, &saved_->previous, nullptr);
  --g_guard_depth;
  delete saved_;
}

const std::atomic<bool>* InterruptGuard::flag() const { return &g_interrupted; }

bool InterruptGuard::interrupted() const { return g_interrupted.load(); }

void exit_interrupted(const std::string& message) {
  std::cout.flush();
  std::cerr << "kolsky: interrupted: " << message << std::endl;
  std::exit(kInterruptedExitStatus);
}

}  // namespace kolsky::pipelines
