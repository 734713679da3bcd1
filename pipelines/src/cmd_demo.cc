// `kolsky demo [--out DIR] [--quick]`: the whole chain on the embedded Specimen III at 100 MPa.
// Each stage is the real subcommand, run as a child `kolsky` process exactly as a user would
// type it (the commands are printed), so the demo doubles as documentation of the chain.
//
// Ctrl-C: the demo forwards one SIGINT to the stage running (a child in its own process group,
// so that the terminal's Ctrl-C reaches it once, through the demo), waits for it to write what
// it finished, starts no further stage, and exits with status 130. A second Ctrl-C ends the
// demo at once, and with it the stage (the child dies with its parent: PR_SET_PDEATHSIG).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/embedded_scenarios.h"
#include "kolsky/pipelines/progress.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {
namespace fs = std::filesystem;

std::string self_path() {
  char buffer[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) throw std::runtime_error("cannot find the kolsky executable (/proc/self/exe)");
  return std::string(buffer, static_cast<std::size_t>(n));
}

// The demo's sizes: chosen so that the full run stays under 5 minutes and --quick under 1 minute
// on a 2-core machine (docs/demo.md records measured times).
struct DemoPlan {
  double element_size_mm;
  double end_time_us;
  int frame_step;
  int dic_subset_radius_px;
  int dic_spacing_px;
  int calibration_budget;
  double start_factor;  // start of the fit, relative to the truth
};

const DemoPlan kFull{4.0, 300.0, 10, 15, 8, 12, 1.3};
const DemoPlan kQuick{5.0, 200.0, 20, 12, 16, 10, 1.3};

// Runs `exe args...` with stdout and stderr appended to `log`, in its own process group, and
// waits for it; the first time `interrupt` is seen set, SIGINT is sent to the child once.
// Returns the waitpid status.
int run_child(const std::string& exe, const std::vector<std::string>& args, const fs::path& log,
              const std::atomic<bool>* interrupt) {
  std::vector<std::string> argv_s = {exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log_name = log.string();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start a demo stage (fork failed)");
  if (pid == 0) {
    // Child: async-signal-safe calls only until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::setpgid(0, 0);
    ::signal(SIGINT, SIG_DFL);
    const int fd = ::open(log_name.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) ::_exit(127);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  bool forwarded = false;
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw std::runtime_error("waiting for a demo stage failed");
    if (!forwarded && interrupt->load()) {
      ::kill(pid, SIGINT);
      forwarded = true;
    }
    ::usleep(50000);  // polls the child and the flag 20 times a second
  }
  return status;
}

constexpr int kDemoStages = 6;  // the "n/6" stages of demo() below

class Stages {
 public:
  Stages(std::string exe, fs::path log, const std::atomic<bool>* interrupt)
      : exe_(std::move(exe)), log_(std::move(log)), interrupt_(interrupt), progress_([] {
          // Whole lines (the stage lines share the terminal): one after each stage.
          ProgressOptions po;
          po.stage = "[demo]";
          po.unit = "stages";
          po.style = ProgressStyle::plain;
          po.stream = &std::cout;
          return po;
        }()) {}
  void run(const std::string& name, const std::vector<std::string>& args) {
    stop_if_interrupted("before stage '" + name + "'");
    std::cout << "[demo] " << name << ": kolsky";
    for (const auto& a : args) std::cout << " " << a;
    std::cout << std::endl;
    const auto t0 = std::chrono::steady_clock::now();
    const int status = run_child(exe_, args, log_, interrupt_);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    total_ += seconds;
    if (interrupt_->load()) {
      // The stage had SIGINT: it wrote what it finished (exit 130) unless it ended otherwise.
      const std::string how = WIFEXITED(status)
                                  ? "exit status " + std::to_string(WEXITSTATUS(status))
                                  : "signal " + std::to_string(WTERMSIG(status));
      exit_interrupted("demo stopped in stage '" + name + "' (" + how + ") after " +
                       std::to_string(static_cast<int>(total_)) + " s; stage logs in " +
                       log_.string());
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      throw std::runtime_error("demo stage '" + name + "' failed (" +
                               (WIFEXITED(status)
                                    ? "exit status " + std::to_string(WEXITSTATUS(status))
                                    : "signal " + std::to_string(WTERMSIG(status))) +
                               "); see " + log_.string());
    }
    std::cout << "[demo] " << name << " done in " << std::fixed << std::setprecision(1) << seconds
              << " s" << std::endl;
    progress_.update(++done_, kDemoStages);
  }
  double total_s() const { return total_; }
  void stop_if_interrupted(const std::string& where) const {
    if (interrupt_->load())
      exit_interrupted("demo stopped " + where + "; logs in " + log_.string());
  }

 private:
  std::string exe_;
  fs::path log_;
  const std::atomic<bool>* interrupt_;
  ProgressReporter progress_;
  int done_ = 0;
  double total_ = 0.0;
};

// Maps calibrated parameter names onto scenario file keys and their units (SI value times
// `scale`), for the final simulation.
std::pair<std::string, double> scenario_key(const std::string& parameter) {
  if (parameter == "youngs_modulus") return {"material.youngs_modulus_GPa", 1e-9};
  if (parameter == "kn_factor") return {"mesh.spring_normal_stiffness_factor", 1.0};
  if (parameter == "ks_factor") return {"mesh.spring_shear_stiffness_factor", 1.0};
  return {"", 1.0};
}

void demo(const fs::path& out, bool quick, int threads) {
  const DemoPlan& plan = quick ? kQuick : kFull;
  fs::create_directories(out / "scenario");
  for (const auto& file : embedded_scenarios()) {
    data::write_file_atomically(out / "scenario" / file.name, file.text);
  }
  // specimen-III.toml: Specimen III at 100 MPa with the default intact interfaces (springs);
  // the study's specimen-III-100MPa.toml, the same scene, selects shared nodes (docs/study.md).
  const fs::path scenario = out / "scenario" / "specimen-III.toml";
  const fs::path case_file = out / "case.h5";
  const fs::path truth = out / "truth.h5";
  const fs::path frames = out / "frames";
  const fs::path log = out / "demo.log";
  for (const auto& old : {case_file, truth, log}) fs::remove(old);
  fs::remove_all(frames);
  std::ostringstream num;
  auto str = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  std::cout << "[demo] Specimen III (beta = 60 deg) at 100 MPa, " << plan.element_size_mm
            << " mm blocks, " << plan.end_time_us << " us" << (quick ? " (quick)" : "")
            << "; output in " << out.string() << ", stage logs in " << log.string() << std::endl;
  const InterruptGuard interrupt;
  Stages stages(self_path(), log, interrupt.flag());
  const std::string t = std::to_string(threads);
  stages.run(
      "1/6 truth simulation and synthetic experiment",
      {"synth", scenario.string(), "--out", case_file.string(), "--frames", frames.string(),
       "--truth", truth.string(), "--element-size-mm", str(plan.element_size_mm), "--end-time-us",
       str(plan.end_time_us), "--frame-step", std::to_string(plan.frame_step), "--threads", t});
  stages.run(
      "2/6 gauge analysis",
      {"pulses", "--scenario", scenario.string(), "--gauges", (frames / "gauges.csv").string(),
       "--time-col", "time_s", "--incident-col", "incident_strain", "--transmitted-col",
       "transmitted_strain", "--out", case_file.string(), "--csv", (out / "pulses.csv").string(),
       "--plot", (out / "pulses.svg").string()});
  std::vector<std::string> dic_args = {"dic", "--reference", (frames / "frame_0000.tif").string(),
                                       "--frames"};
  {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(frames)) {
      const std::string n = entry.path().filename().string();
      if (n.rfind("frame_", 0) == 0 && entry.path().extension() == ".tif" &&
          n != "frame_0000.tif") {
        names.push_back(entry.path().string());
      }
    }
    std::sort(names.begin(), names.end());
    dic_args.insert(dic_args.end(), names.begin(), names.end());
  }
  for (const auto& a : {std::string("--case"), case_file.string(), std::string("--frame-times"),
                        (frames / "frame_times.txt").string(), std::string("--subset-radius"),
                        std::to_string(plan.dic_subset_radius_px), std::string("--spacing"),
                        std::to_string(plan.dic_spacing_px), std::string("--threads"), t,
                        std::string("--out"), case_file.string()}) {
    dic_args.push_back(a);
  }
  stages.run("3/6 DIC on the frames", dic_args);
  // The calibrated constant is the specimen's Young's modulus, from start_factor times the
  // truth. kn_factor, the first choice, is nearly a null direction: with the penalty stiffness
  // of model.h it changes the intact mesh's compliance by about 2 % per unit, so that a
  // stiffness difference of a few tenths of a per cent between truth and fit (the modulus fit
  // lands 0.3 % off) moves it by tens of per cent (docs/demo.md).
  double true_modulus_Pa = 0.0;
  {
    const data::CaseReader reader(case_file);
    true_modulus_Pa = data::read_setup(reader).material.youngs_modulus_Pa;
  }
  stages.run(
      "4/6 calibration from a perturbed start",
      {"calibrate", case_file.string(), "--fit", "youngs_modulus", "--start",
       "youngs_modulus_GPa=" + str(plan.start_factor * true_modulus_Pa * 1e-9), "--budget",
       std::to_string(plan.calibration_budget), "--threads", t, "--out", case_file.string()});
  // The calibrated scenario: the stored setup with the fitted values.
  {
    const data::CaseReader reader(case_file);
    data::Scenario s = data::read_setup(reader);
    std::vector<data::ScenarioOverride> overrides;
    const auto names = reader.read_strings("/calibration/parameters/name");
    const auto values = reader.read_vector("/calibration/parameters/result");
    const auto free = reader.read_int_vector("/calibration/parameters/free");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto [key, scale] = scenario_key(names[i]);
      if (free[i] != 0 && !key.empty()) overrides.push_back({key, values[i] * scale});
    }
    s = data::override_scenario(s, overrides);
    data::write_file_atomically(
        out / "scenario" / "calibrated.toml",
        "# Specimen III at 100 MPa with the demo's calibrated constants (kolsky demo)\n" +
            s.resolved_toml);
  }
  stages.run("5/6 simulation with the calibrated constants",
             {"simulate", (out / "scenario" / "calibrated.toml").string(), "--out",
              case_file.string(), "--threads", t});
  stages.run("6/6 report", {"report", case_file.string(), "--out", (out / "report").string()});
  std::cout << "[demo] all stages in " << std::fixed << std::setprecision(1) << stages.total_s()
            << " s\n"
            << (out / "report" / "report.html").string() << std::endl;
}

}  // namespace

void add_demo_command(CLI::App& app) {
  struct Args {
    std::string out = "kolsky-demo";
    bool quick = false;
    int threads = 2;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "demo",
      "The whole chain on the embedded Specimen III at 100 MPa: simulate the truth, make a "
      "synthetic experiment, analyse the gauges, run DIC, calibrate from a perturbed start, "
      "write the report");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", a->quick, "Coarser and shorter, under a minute (for tests)");
  add_threads_option(cmd, &a->threads, "Threads for each stage")->capture_default_str();
  cmd->callback([a] { demo(a->out, a->quick, a->threads); });
}

}  // namespace kolsky::pipelines
