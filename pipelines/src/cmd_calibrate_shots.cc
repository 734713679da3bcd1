// `kolsky calibrate CASE1.h5 CASE2.h5 ... --fit NAMES [--per-shot NAMES] --out OUT.h5`: one
// material from several shots (docs/calibration.md, "Several shots"; calibrate/multi_shot.h).
// Each case file is a shot named by its file stem; the material of every /setup must agree
// key by key. The joint result is written to OUT's /calibration (OUT starts as a copy of the
// first case file), with /calibration/shots for the per-shot figures.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "calibrate_args.h"
#include "kolsky/calibrate/calibration_io.h"
#include "kolsky/calibrate/cdem_forward_model.h"
#include "kolsky/calibrate/multi_shot.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/case_file.h"
#include "kolsky/data/error.h"
#include "kolsky/pipelines/progress.h"

namespace kolsky::pipelines {
namespace {

namespace cal = kolsky::calibrate;

struct LoadedShot {
  std::filesystem::path path;
  std::string name;
  data::Scenario scenario;
  int schema_version = 0;
  std::map<std::string, std::string> material;  // /setup resolved material.* key -> value
  cal::Measurements measurements;
  std::string uses;  // "pulses and DIC", "pulses only", "DIC only"
};

LoadedShot load_shot(const std::filesystem::path& path, const cal::CalibrationConfig& cfg) {
  if (!std::filesystem::exists(path)) throw data::InputError(path.string() + ": no such case file");
  LoadedShot s;
  s.path = path;
  s.name = path.stem().string();
  if (s.name.empty() || s.name.find_first_of("@,/") != std::string::npos) {
    throw data::InputError(path.string() + ": the file's stem '" + s.name +
                           "' names the shot and must not hold '@', ',' or '/'");
  }
  const data::CaseReader reader(path);
  s.schema_version = reader.schema_version();
  s.scenario = data::read_setup(reader);
  for (const auto& r : s.scenario.resolved) {
    if (r.key.rfind("material.", 0) == 0) s.material[r.key] = r.file_value + " " + r.file_unit;
  }
  const cal::CaseDataOptions dopt = case_data_options(cfg);
  // A shot is used for what it has: pulses and DIC, pulses only, or DIC only.
  if (cal::has_measured_pulses(reader)) {
    s.measurements = cal::read_measurements(reader, s.scenario.camera, dopt);
  } else if (auto d = cal::read_dic_series(reader, s.scenario.camera, dopt)) {
    s.measurements.dic.push_back(std::move(*d));
  }
  const bool pulses = !s.measurements.gauges.empty(), dic = !s.measurements.dic.empty();
  if (!pulses && !dic) {
    throw data::InputError(path.string() +
                           ": neither measured pulses (/experiment/pulses/eps_r; run `kolsky "
                           "pulses`) nor DIC (/dic/u_px) to compare with");
  }
  s.uses = pulses && dic ? "pulses and DIC" : (pulses ? "pulses only" : "DIC only");
  return s;
}

// Refuses shots of different materials or case-file schema versions, naming the differing key.
void check_same_material(const std::vector<LoadedShot>& shots) {
  const LoadedShot& first = shots.front();
  for (std::size_t i = 1; i < shots.size(); ++i) {
    const LoadedShot& s = shots[i];
    if (s.schema_version != first.schema_version) {
      throw data::InputError(s.path.string() + ": kolsky_schema_version " +
                             std::to_string(s.schema_version) + " differs from " +
                             first.path.string() + "'s " + std::to_string(first.schema_version) +
                             "; shots of one calibration must share the case-file version");
    }
    std::set<std::string> keys;
    for (const auto& [k, v] : first.material) keys.insert(k);
    for (const auto& [k, v] : s.material) keys.insert(k);
    for (const auto& k : keys) {
      const auto a = first.material.find(k), b = s.material.find(k);
      const std::string va = a == first.material.end() ? "(not set)" : a->second;
      const std::string vb = b == s.material.end() ? "(not set)" : b->second;
      if (va != vb) {
        throw data::InputError(s.path.string() + ": /setup " + k + " = " + vb + " differs from " +
                               first.path.string() + "'s " + va +
                               "; the shots of one calibration must be of one material");
      }
    }
  }
}

void print_summary(const cal::MultiShotSummary& m, const std::vector<LoadedShot>& shots) {
  const cal::Summary& s = m.joint;
  std::cout << "\n" << cal::termination_name(s.termination) << ": " << m.message << "\n";
  std::cout << free_parameter_table(s, 28) << std::left;
  for (const auto& d : s.uncertainty.unidentified) {
    std::cout << "not determined by the shots: " << d.description << "\n";
  }
  std::cout << "shots:\n";
  for (std::size_t i = 0; i < m.shots.size(); ++i) {
    const auto& f = m.shots[i];
    std::cout << "  " << std::setw(16) << f.name << " " << shots[i].uses << "; breaks "
              << f.tensile_breaks << " tensile, " << f.shear_breaks << " shear";
    if (f.shear_breaks > 0) {
      std::cout << " at " << std::setprecision(3) << f.shear_pressure_min_Pa / 1e6 << " to "
                << f.shear_pressure_max_Pa / 1e6 << " MPa (median "
                << f.shear_pressure_median_Pa / 1e6 << ")";
    }
    std::cout << "; rms";
    for (const auto& b : f.blocks) {
      std::cout << " " << b.name << " " << std::setprecision(3) << b.rms_start << " -> "
                << b.rms_final;
    }
    std::cout << "\n";
  }
  if (m.shear_breaks > 0) {
    std::cout << "envelope sampled at P = " << std::setprecision(3) << m.shear_pressure_min_Pa / 1e6
              << " to " << m.shear_pressure_max_Pa / 1e6 << " MPa (" << m.shear_breaks
              << " shear breaks)\n";
  }
  if (!s.uncertainty.derived.empty()) {
    std::cout << std::setw(36) << "envelope quantity" << std::setw(16) << "result" << std::setw(16)
              << "sd"
              << "definition\n";
    for (const auto& d : s.uncertainty.derived) {
      const bool stress = d.unit == "Pa";
      const double f = stress ? 1e-6 : 1.0;
      const std::string unit = stress ? "MPa" : "1";
      std::cout << std::setw(36) << d.name << std::setw(16) << format_value(d.value * f, unit)
                << std::setw(16)
                << (d.determined ? format_value(d.sd * f, unit) : std::string("not determined"))
                << d.description << "\n";
    }
  }
  if (!m.subsets.empty()) {
    std::cout << "singular values (scaled Jacobian) with and without each shot:\n";
    std::cout << "  " << std::setw(24) << "all shots";
    for (double v : s.uncertainty.singular_values) std::cout << " " << std::setprecision(4) << v;
    std::cout << "\n";
    for (const auto& a : m.subsets) {
      std::cout << "  " << std::setw(24) << a.label;
      if (!a.computed) {
        std::cout << " " << a.message << "\n";
        continue;
      }
      for (double v : a.singular_values) std::cout << " " << std::setprecision(4) << v;
      std::cout << "\n";
    }
  }
  if (m.design.computed) {
    std::cout << "design: " << m.design.message << "; now " << m.design.target << " sd "
              << std::setprecision(4) << m.design.current_sd << "\n";
    for (const auto& r : m.design.ranking) {
      std::cout << "  " << std::setw(20) << r.candidate;
      if (!r.ok) {
        std::cout << " " << r.message << "\n";
        continue;
      }
      std::cout << " predicted sd of " << m.design.target << " "
                << (std::isfinite(r.target_sd) ? format_value(r.target_sd, "")
                                               : std::string("not determined"));
      for (std::size_t j = 0; j < r.free_names.size(); ++j) {
        if (cal::split_per_shot_name(r.free_names[j]).second.empty() && std::isfinite(r.sd[j])) {
          std::cout << "; " << r.free_names[j] << " " << format_value(r.sd[j], "");
        }
      }
      std::cout << "\n";
    }
  }
  std::cout << s.simulations << " simulations (" << s.failed_simulations << " failed), "
            << std::setprecision(3) << s.wall_time_s << " s, cost " << s.initial_cost << " -> "
            << s.final_cost << (s.converged() ? "" : "  [NOT CONVERGED]") << std::right << "\n";
}

// /calibration/shots: the shots, their breaks, the subsets' singular values and the design.
void write_shots(data::GroupWriter& g, const cal::MultiShotSummary& m,
                 const std::vector<LoadedShot>& shots) {
  std::vector<std::string> names, files, uses;
  std::vector<double> pmin, pmax, pmed;
  std::vector<std::int64_t> shear, tension;
  for (std::size_t i = 0; i < m.shots.size(); ++i) {
    names.push_back(m.shots[i].name);
    files.push_back(shots[i].path.string());
    uses.push_back(shots[i].uses);
    pmin.push_back(m.shots[i].shear_pressure_min_Pa);
    pmax.push_back(m.shots[i].shear_pressure_max_Pa);
    pmed.push_back(m.shots[i].shear_pressure_median_Pa);
    shear.push_back(m.shots[i].shear_breaks);
    tension.push_back(m.shots[i].tensile_breaks);
  }
  g.write_strings("name", names);
  g.write_strings("file", files);
  g.write_strings("uses", uses);
  g.write("shear_pressure_min", pmin, "Pa");
  g.write("shear_pressure_max", pmax, "Pa");
  g.write("shear_pressure_median", pmed, "Pa");
  g.write("shear_breaks", shear, "1");
  g.write("tensile_breaks", tension, "1");
  std::vector<std::string> labels, sv_text;
  for (const auto& a : m.subsets) {
    labels.push_back(a.label);
    std::ostringstream t;
    t << std::setprecision(6);
    if (!a.computed) t << a.message;
    for (double v : a.singular_values) t << v << " ";
    sv_text.push_back(t.str());
  }
  g.write_strings("subset_label", labels);
  g.write_strings("subset_singular_values", sv_text);
  if (m.design.computed) {
    g.set_attribute("design_target", m.design.target);
    g.set_attribute("design_current_sd", m.design.current_sd);
    std::vector<std::string> cand;
    std::vector<double> sd;
    for (const auto& r : m.design.ranking) {
      cand.push_back(r.candidate);
      sd.push_back(r.target_sd);
    }
    g.write_strings("design_candidate", cand);
    g.write("design_predicted_sd", sd, "1");
  }
}

}  // namespace

void run_calibrate_shots(const CalibrateArgs& a) {
  if (a.out.empty()) {
    throw data::InputError("--out: name the case file for the joint result of several shots");
  }
  const std::filesystem::path out = a.out;
  data::check_output_path(out, "--out");
  for (const auto& c : a.case_files) {
    if (std::filesystem::exists(c) && std::filesystem::exists(out) &&
        std::filesystem::equivalent(c, out)) {
      throw data::InputError("--out: names the input case file " + c);
    }
  }
  const cal::CalibrationConfig cfg = calibration_config(a);
  if (cfg.staged.value_or(false)) throw data::InputError("--staged: not with several case files");
  std::vector<LoadedShot> shots;
  std::set<std::string> names;
  for (const auto& c : a.case_files) {
    shots.push_back(load_shot(c, cfg));
    if (!names.insert(shots.back().name).second) {
      throw data::InputError(c + ": another case file has the same stem '" + shots.back().name +
                             "', which names the shot");
    }
  }
  check_same_material(shots);

  // Shared parameters from the first shot; a simulation parameter whose scenario value differs
  // between shots (the mesh's spring factors, a geometry-dependent setting) stays each shot's
  // own: fixed per shot, or refused when it is to be fitted shared.
  std::vector<cal::Parameter> params = calibration_parameters(shots.front().scenario, cfg);
  std::vector<std::string> per_shot;
  {
    std::stringstream in(a.per_shot);
    std::string item;
    while (std::getline(in, item, ',')) {
      if (item.empty()) continue;
      if (!cal::find_parameter(params, item)) {
        throw data::InputError("--per-shot: '" + item + "' is not a parameter of these shots");
      }
      per_shot.push_back(item);
    }
  }
  std::vector<cal::Parameter> own;  // NAME@SHOT of differing scenario values
  for (auto& p : params) {
    if (p.role != cal::Role::simulation) continue;
    if (std::find(per_shot.begin(), per_shot.end(), p.name) != per_shot.end()) continue;
    bool differs = false;
    for (const auto& s : shots) {
      const auto d = cal::default_parameters(s.scenario);
      const cal::Parameter* q = cal::find_parameter(d, p.name);
      differs =
          differs ||
          (q &&
           q->value !=
               cal::find_parameter(cal::default_parameters(shots.front().scenario), p.name)->value);
    }
    if (!differs) continue;
    if (p.free) {
      throw data::InputError("--fit: " + p.name +
                             " differs between the shots' scenarios; fit it per shot (--per-shot " +
                             p.name + ") or give the shots the same value");
    }
    for (const auto& s : shots) {
      const auto d = cal::default_parameters(s.scenario);
      cal::Parameter q = *cal::find_parameter(d, p.name);
      q.name = cal::per_shot_name(p.name, s.name);
      own.push_back(q);
    }
    p.name.clear();  // removed below
  }
  params.erase(std::remove_if(params.begin(), params.end(),
                              [](const cal::Parameter& p) { return p.name.empty(); }),
               params.end());
  params.insert(params.end(), own.begin(), own.end());

  cal::MultiShotOptions mopt;
  mopt.fit = calibration_options(cfg);
  mopt.per_shot = per_shot;

  // Models: one mesh per shot (gmsh is not thread-safe: here, one after the other).
  std::vector<std::unique_ptr<cal::CdemForwardModel>> models;
  std::vector<cal::ShotInput> inputs;
  auto make_model = [&](const data::Scenario& scenario) {
    cal::CdemOptions copt;
    copt.fracture = a.fracture;
    const cal::CdemForwardModel probe(scenario, copt);
    copt.time_step_s = 0.8 * probe.stable_time_step_s(cal::simulation_values_of(params));
    return std::make_unique<cal::CdemForwardModel>(scenario, probe.mesh(), copt);
  };
  std::cout << "kolsky calibrate: " << shots.size() << " shots of "
            << shots.front().scenario.material.name << "\n";
  for (const auto& s : shots) {
    models.push_back(make_model(s.scenario));
    std::cout << "  " << s.name << ": " << models.back()->mesh().triangles.size() << " blocks, "
              << s.uses << "\n";
    cal::ShotInput in;
    in.name = s.name;
    in.model = models.back().get();
    in.measurements = s.measurements;
    inputs.push_back(std::move(in));
  }
  // Experiment design: the first shot at other loads.
  std::vector<data::Scenario> candidate_scenes;
  if (!a.design_target.empty()) {
    mopt.design_target = a.design_target;
    std::stringstream in(a.design_loads_MPa);
    std::string item;
    while (std::getline(in, item, ',')) {
      if (item.empty()) continue;
      double mpa = 0.0;
      try {
        mpa = std::stod(item);
      } catch (const std::exception&) {
        throw data::InputError("--design-loads-MPa: '" + item + "' is not a number");
      }
      if (!(mpa > 0.0) || !std::isfinite(mpa)) {
        throw data::InputError("--design-loads-MPa: " + item + " must be positive");
      }
      data::Scenario c = shots.front().scenario;
      c.loading.peak_Pa = mpa * 1e6;
      models.push_back(make_model(c));
      cal::DesignCandidate cand;
      std::ostringstream name;
      name << "peak-" << mpa << "MPa";
      cand.name = name.str();
      cand.model = models.back().get();
      cand.layout = shots.front().measurements;
      mopt.candidates.push_back(std::move(cand));
    }
    if (mopt.candidates.empty()) {
      throw data::InputError("--design-target: give the candidates with --design-loads-MPa");
    }
  } else if (!a.design_loads_MPa.empty()) {
    throw data::InputError("--design-loads-MPa: name the constant with --design-target");
  }
  std::string why;
  if (!mopt.validate(&why)) throw data::InputError(why);

  std::optional<InterruptGuard> interrupt;
  interrupt.emplace();
  mopt.fit.interrupt = interrupt->flag();
  std::cout << "  budget " << mopt.fit.max_simulations << " simulations on " << mopt.fit.num_threads
            << " threads\n  stage  iter         cost   sims   wall_s\n";
  const cal::MultiShotSummary m =
      cal::calibrate_shots(inputs, params, mopt, [&](const cal::IterationRecord& r) {
        std::cout << "  " << std::setw(5) << r.stage << std::setw(6) << r.iteration << std::setw(13)
                  << std::setprecision(6) << r.cost << std::setw(7) << r.simulations << std::setw(9)
                  << std::setprecision(3) << r.wall_time_s
                  << (r.step_accepted ? "" : "  (rejected)") << std::endl;
      });
  interrupt.reset();
  if (m.termination == cal::Termination::invalid_start) {
    throw data::InputError("calibration not started: " + m.message);
  }
  print_summary(m, shots);
  std::filesystem::copy_file(shots.front().path, out,
                             std::filesystem::copy_options::overwrite_existing);
  data::update_case_file(out, "/calibration", [&](data::GroupWriter& g) {
    cal::write_calibration(g, m.joint, mopt.fit);
    data::GroupWriter sg = g.subgroup("shots");
    write_shots(sg, m, shots);
  });
  std::cout << "wrote " << out.string() << " /calibration (joint, /calibration/shots)\n";
  if (m.termination == cal::Termination::failed) {
    throw std::runtime_error("calibration failed: " + m.message);
  }
}

}  // namespace kolsky::pipelines
