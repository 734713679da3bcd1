// `kolsky demo [--out DIR] [--quick]`: the whole chain on the embedded Specimen III at 100 MPa.
// Each stage is the library call its subcommand makes (kolsky/pipelines/*_stage.h), in this
// process; the demo prints the equivalent `kolsky` command line of each, so that it doubles as
// documentation of the chain, and writes the stages' accounts, notices and progress to
// DIR/demo.log.
//
// Ctrl-C: one SIGINT sets the flag every stage is given; the running stage stops, keeps and
// marks what it finished as its subcommand does (docs/architecture.md, "Progress and
// interruption"), no further stage starts, and the demo exits with status 130. A second Ctrl-C
// ends the process at once.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include "commands.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/calibrate_stage.h"
#include "kolsky/pipelines/crack_comparison.h"
#include "kolsky/pipelines/dic_stage.h"
#include "kolsky/pipelines/embedded_scenarios.h"
#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/pulses_stage.h"
#include "kolsky/pipelines/report_stage.h"
#include "kolsky/pipelines/simulate_stage.h"
#include "kolsky/pipelines/synthetic_experiment.h"
#include "threads_option.h"

namespace kolsky::pipelines {
namespace {
namespace fs = std::filesystem;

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

constexpr int kDemoStages = 6;  // the "n/6" stages of demo() below

// Runs the demo's stages in turn: the command line printed, the stage's callbacks to the log,
// its time, and the stop on Ctrl-C.
class Stages {
 public:
  Stages(fs::path log, const std::atomic<bool>* interrupt)
      : log_path_(std::move(log)),
        log_(log_path_, std::ios::app),
        interrupt_(interrupt),
        progress_([] {
          // Whole lines (the stage lines share the terminal): one after each stage.
          ProgressOptions po;
          po.stage = "[demo]";
          po.unit = "stages";
          po.style = ProgressStyle::plain;
          po.stream = &std::cout;
          return po;
        }()) {
    if (!log_) throw data::OutputError("cannot write the demo's log " + log_path_.string());
  }

  // The callbacks of one stage: its account and notices as lines of the log, its progress as
  // plain lines there (one reporter per phase), the demo's interrupt flag.
  StageCallbacks callbacks(const std::string& stage) {
    StageCallbacks cb;
    cb.log = [this](const std::string& line) { log_ << line << "\n" << std::flush; };
    cb.notice = [this](const std::string& line) { log_ << line << "\n" << std::flush; };
    cb.progress = [this, stage](const std::string& phase, double done, double total) {
      if (!reporter_ || phase != phase_) {
        phase_ = phase;
        ProgressOptions po;
        po.stage = stage + (phase == stage ? "" : ": " + phase);
        po.unit = phase == "simulation" || phase == "simulate" ? "us" : "";
        po.unit_scale = po.unit == "us" ? 1e6 : 1.0;
        po.style = ProgressStyle::plain;
        po.stream = &log_;
        reporter_.emplace(po);
      }
      reporter_->update(done, total);
    };
    cb.interrupt = interrupt_;
    return cb;
  }

  // `command` is the equivalent command line (printed); `work` runs the stage and returns how
  // it ended. An exception of the stage is the demo's failure, named by the stage.
  void run(const std::string& name, const std::vector<std::string>& command,
           const std::function<StageTermination()>& work) {
    stop_if_interrupted("before stage '" + name + "'");
    std::cout << "[demo] " << name << ": kolsky";
    log_ << "$ kolsky";
    for (const auto& a : command) {
      std::cout << " " << a;
      log_ << " " << a;
    }
    std::cout << std::endl;
    log_ << std::endl;
    const auto t0 = std::chrono::steady_clock::now();
    StageTermination how = StageTermination::failed;
    try {
      how = work();
    } catch (const std::exception& e) {
      log_ << e.what() << std::endl;
      throw std::runtime_error("demo stage '" + name + "' failed: " + e.what() + "; see " +
                               log_path_.string());
    }
    reporter_.reset();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    total_ += seconds;
    if (how == StageTermination::interrupted || interrupt_->load()) {
      exit_interrupted("demo stopped in stage '" + name + "' (" + stage_termination_name(how) +
                       ") after " + std::to_string(static_cast<int>(total_)) +
                       " s; stage logs in " + log_path_.string());
    }
    if (how == StageTermination::failed)
      throw std::runtime_error("demo stage '" + name + "' failed; see " + log_path_.string());
    std::cout << "[demo] " << name << " done in " << std::fixed << std::setprecision(1) << seconds
              << " s" << std::endl;
    progress_.update(++done_, kDemoStages);
  }
  double total_s() const { return total_; }
  void stop_if_interrupted(const std::string& where) const {
    if (interrupt_->load())
      exit_interrupted("demo stopped " + where + "; logs in " + log_path_.string());
  }
  std::ostream& log() { return log_; }

 private:
  fs::path log_path_;
  std::ofstream log_;
  const std::atomic<bool>* interrupt_;
  ProgressReporter progress_;
  std::optional<ProgressReporter> reporter_;
  std::string phase_;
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
  auto str = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  std::cout << "[demo] Specimen III (beta = 60 deg) at 100 MPa, " << plan.element_size_mm
            << " mm blocks, " << plan.end_time_us << " us" << (quick ? " (quick)" : "")
            << "; output in " << out.string() << ", stage logs in " << log.string() << std::endl;
  const InterruptGuard interrupt;
  Stages stages(log, interrupt.flag());
  const std::string t = std::to_string(threads);

  stages.run(
      "1/6 truth simulation and synthetic experiment",
      {"synth", scenario.string(), "--out", case_file.string(), "--frames", frames.string(),
       "--truth", truth.string(), "--element-size-mm", str(plan.element_size_mm), "--end-time-us",
       str(plan.end_time_us), "--frame-step", std::to_string(plan.frame_step), "--threads", t},
      [&] {
        const data::Scenario s = data::override_scenario(
            data::load_scenario(scenario), {{"mesh.max_element_size_mm", plan.element_size_mm},
                                            {"output.end_time_us", plan.end_time_us}});
        SynthOptions o;
        o.case_path = case_file;
        o.frames_dir = frames;
        o.truth_case_path = truth;
        o.frame_step = plan.frame_step;
        o.num_threads = threads;
        const StageCallbacks cb = stages.callbacks("synth");
        o.progress = cb.log;
        o.phase_progress = cb.progress;
        o.interrupt = cb.interrupt;
        const SynthSummary r = make_synthetic_experiment(s, o);
        cb.record("synth: " + r.message);
        return r.termination;
      });

  const fs::path pulses_csv = out / "pulses.csv", pulses_svg = out / "pulses.svg";
  stages.run("2/6 gauge analysis",
             {"pulses", "--scenario", scenario.string(), "--gauges",
              (frames / "gauges.csv").string(), "--time-col", "time_s", "--incident-col",
              "incident_strain", "--transmitted-col", "transmitted_strain", "--out",
              case_file.string(), "--csv", pulses_csv.string(), "--plot", pulses_svg.string()},
             [&] {
               PulsesOptions o;
               o.scenario = scenario.string();
               o.gauges = {(frames / "gauges.csv").string()};
               o.time_col = "time_s";
               o.incident_cols = {"incident_strain"};
               o.transmitted_cols = {"transmitted_strain"};
               o.out = case_file.string();
               o.csv = pulses_csv.string();
               o.plot = pulses_svg.string();
               o.callbacks = stages.callbacks("pulses");
               return pulses_stage(o).termination;
             });

  std::vector<std::string> frame_files;
  for (const auto& entry : fs::directory_iterator(frames)) {
    const std::string n = entry.path().filename().string();
    if (n.rfind("frame_", 0) == 0 && entry.path().extension() == ".tif" && n != "frame_0000.tif")
      frame_files.push_back(entry.path().string());
  }
  std::sort(frame_files.begin(), frame_files.end());
  std::vector<std::string> dic_command = {"dic", "--reference",
                                          (frames / "frame_0000.tif").string(), "--frames"};
  dic_command.insert(dic_command.end(), frame_files.begin(), frame_files.end());
  for (const auto& a : {std::string("--case"), case_file.string(), std::string("--frame-times"),
                        (frames / "frame_times.txt").string(), std::string("--subset-radius"),
                        std::to_string(plan.dic_subset_radius_px), std::string("--spacing"),
                        std::to_string(plan.dic_spacing_px), std::string("--threads"), t,
                        std::string("--out"), case_file.string()}) {
    dic_command.push_back(a);
  }
  stages.run("3/6 DIC on the frames", dic_command, [&] {
    DicStageOptions o;
    o.reference = frames / "frame_0000.tif";
    o.frames = frame_files;
    o.scenario_case = case_file;
    o.frame_times_file = frames / "frame_times.txt";
    o.subset_radius_px = plan.dic_subset_radius_px;
    o.spacing_px = plan.dic_spacing_px;
    o.num_threads = threads;
    o.case_path = case_file;
    o.callbacks = stages.callbacks("dic");
    const DicStageSummary r = dic_stage(o);
    o.callbacks.record("dic: " + r.message);
    return r.termination;
  });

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
  const std::string start = "youngs_modulus_GPa=" + str(plan.start_factor * true_modulus_Pa * 1e-9);
  stages.run(
      "4/6 calibration from a perturbed start",
      {"calibrate", case_file.string(), "--fit", "youngs_modulus", "--start", start, "--budget",
       std::to_string(plan.calibration_budget), "--threads", t, "--out", case_file.string()},
      [&] {
        CalibrateOptions o;
        o.case_file = case_file.string();
        o.out = case_file.string();
        o.fit = "youngs_modulus";
        o.start = start;
        o.budget = plan.calibration_budget;
        o.threads = threads;
        o.callbacks = stages.callbacks("calibrate");
        return calibrate_stage(o).termination;
      });
  // The calibrated scenario: the stored setup with the fitted values.
  const fs::path calibrated = out / "scenario" / "calibrated.toml";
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
        calibrated,
        "# Specimen III at 100 MPa with the demo's calibrated constants (kolsky demo)\n" +
            s.resolved_toml);
  }
  stages.run(
      "5/6 simulation with the calibrated constants",
      {"simulate", calibrated.string(), "--out", case_file.string(), "--threads", t}, [&] {
        SimulateOptions o;
        o.scenario_file = calibrated;
        o.scenario = data::load_scenario(calibrated);
        o.case_path = case_file;
        o.run.num_threads = threads;
        o.run.progress_interval_steps = 200;  // as kolsky simulate
        o.callbacks = stages.callbacks("simulate");
        const SimulateSummary r = simulate_stage(o);
        o.callbacks.record("simulate: " + r.message + " -> " + r.written.written_to.string());
        return r.termination;
      });
  // The crack comparison (kolsky compare-cracks) when the simulation broke springs and the DIC
  // found cracks, so that the report shows /comparison/cracks. The demo's scene runs without
  // fracture (as kolsky simulate without --fracture): no springs break and this is skipped.
  bool compare = false;
  {
    const data::CaseReader reader(case_file);
    compare = reader.exists("/dic/cracks") && reader.exists("/simulation/springs/open_time");
  }
  if (compare) {
    std::cout << "[demo] crack comparison: kolsky compare-cracks " << case_file.string()
              << std::endl;
    const CrackComparisonOptions o;
    CrackComparison c;
    {
      const data::CaseReader reader(case_file);
      c = compare_cracks(reader, reader, o);
    }
    write_crack_comparison(case_file, c, o);
    stages.log() << "compare-cracks: " << (c.agree ? "agree: " : "disagree: ") << c.message
                 << std::endl;
  } else {
    stages.log() << "no crack comparison: /simulation has no broken springs (run without "
                    "fracture)"
                 << std::endl;
  }
  const fs::path report_dir = out / "report";
  stages.run("6/6 report", {"report", case_file.string(), "--out", report_dir.string()}, [&] {
    ReportStageOptions o;
    o.case_path = case_file;
    o.out_dir = report_dir;
    o.callbacks = stages.callbacks("report");
    const ReportStageSummary r = report_stage(o);
    o.callbacks.record("report: " + r.message);
    for (const auto& m : r.report.missing) o.callbacks.record("report: missing " + m);
    return r.termination;
  });
  std::cout << "[demo] all stages in " << std::fixed << std::setprecision(1) << stages.total_s()
            << " s\n"
            << (report_dir / "report.html").string() << std::endl;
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
