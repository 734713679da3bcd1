#include "kolsky/calibrate/calibration_io.h"

#include <toml++/toml.h>

#include <cmath>
#include <sstream>

#include "kolsky/data/error.h"

namespace kolsky::calibrate {
namespace {

struct Suffix {
  const char* text;
  double to_si;
};
constexpr Suffix kSuffixes[] = {{"_J_m2", 1.0}, {"_kPa", 1e3}, {"_MPa", 1e6}, {"_GPa", 1e9},
                                {"_Pa", 1.0},   {"_ms", 1e-3}, {"_us", 1e-6}, {"_ns", 1e-9},
                                {"_mm", 1e-3},  {"_um", 1e-6}, {"_s", 1.0},   {"_m", 1.0}};

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  const auto b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::string where(const toml::node& n, const std::string& file) {
  std::ostringstream s;
  s << file << ":" << n.source().begin.line;
  return s.str();
}

double number(const toml::node& n, const std::string& key, const std::string& file) {
  if (auto v = n.value<double>()) return *v;
  throw data::InputError(file, static_cast<int>(n.source().begin.line), key,
                         "calibration key '" + key + "' must be a number");
}

}  // namespace

std::pair<std::string, double> parse_named_value(const std::string& key, double value,
                                                 const std::string& source) {
  if (is_known_parameter(key)) return {key, value};
  for (const Suffix& s : kSuffixes) {
    if (!ends_with(key, s.text)) continue;
    const std::string base = key.substr(0, key.size() - std::string(s.text).size());
    if (is_known_parameter(base)) return {base, value * s.to_si};
  }
  throw data::InputError(source + ": unknown calibration parameter '" + key +
                         "' (names: see `kolsky calibrate --help`; units as suffix, e.g. "
                         "tensile_strength_MPa, time_offset_us)");
}

namespace {

// "a=1.2, b_MPa=3" -> {("a", 1.2), ("b_MPa", 3)}: names as written, values as numbers.
std::vector<std::pair<std::string, double>> split_assignments(const std::string& text,
                                                              const std::string& source) {
  std::vector<std::pair<std::string, double>> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw data::InputError(source + ": expected NAME=VALUE, got '" + item + "'");
    }
    const std::string name = trim(item.substr(0, eq));
    const std::string value = trim(item.substr(eq + 1));
    double v = 0.0;
    try {
      std::size_t used = 0;
      v = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      throw data::InputError(source + ": value of " + name + " is not a number: '" + value + "'");
    }
    out.emplace_back(name, v);
  }
  return out;
}

}  // namespace

std::map<std::string, double> parse_assignments(const std::string& text,
                                                const std::string& source) {
  std::map<std::string, double> out;
  for (const auto& [name, v] : split_assignments(text, source)) {
    out.insert(parse_named_value(name, v, source));
  }
  return out;
}

std::map<std::string, double> parse_internal_steps(const std::string& text,
                                                   const std::string& source) {
  std::map<std::string, double> out;
  for (const auto& [name, v] : split_assignments(text, source)) {
    if (!is_known_parameter(name)) {
      throw data::InputError(source +
                             ": expected NAME=STEP with a parameter name and no unit "
                             "(the step is in internal units), got '" +
                             name + "'");
    }
    out[name] = v;
  }
  return out;
}

GaugeChannel parse_channel(const std::string& name, const std::string& source) {
  if (name == "incident") return GaugeChannel::incident;
  if (name == "reflected") return GaugeChannel::reflected;
  if (name == "transmitted") return GaugeChannel::transmitted;
  if (name == "stress") return GaugeChannel::stress;
  throw data::InputError(source + ": unknown gauge channel '" + name +
                         "' (incident, reflected, transmitted, stress)");
}

RobustLoss parse_loss(const std::string& name, const std::string& source) {
  if (name == "none") return RobustLoss::none;
  if (name == "huber") return RobustLoss::huber;
  if (name == "cauchy") return RobustLoss::cauchy;
  throw data::InputError(source + ": unknown robust loss '" + name + "' (none, huber, cauchy)");
}

CalibrationConfig read_calibration_config(const std::filesystem::path& path) {
  const std::string file = path.string();
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw data::InputError(file, static_cast<int>(e.source().begin.line), "",
                           std::string(e.description()));
  }
  CalibrationConfig c;
  const toml::table* t = root["calibration"].as_table();
  if (!t) throw data::InputError(file, 0, "calibration", "no [calibration] table");
  for (const auto& [k, node] : *t) {
    const std::string key(k.str());
    const int line = static_cast<int>(node.source().begin.line);
    auto strings = [&]() {
      std::vector<std::string> v;
      const toml::array* a = node.as_array();
      if (!a) throw data::InputError(file, line, key, key + " must be an array of strings");
      for (const auto& e : *a) {
        auto s = e.value<std::string>();
        if (!s) throw data::InputError(file, line, key, key + " must be an array of strings");
        v.push_back(*s);
      }
      return v;
    };
    auto integer = [&]() {
      auto v = node.value<int64_t>();
      if (!v || *v < 1)
        throw data::InputError(file, line, key, key + " must be a positive integer");
      return static_cast<int>(*v);
    };
    if (key == "fit") {
      c.fit = strings();
      for (const auto& n : c.fit) {
        if (!is_known_parameter(n)) {
          throw data::InputError(file, line, key, "unknown calibration parameter '" + n + "'");
        }
      }
    } else if (key == "budget") {
      c.budget = integer();
    } else if (key == "threads") {
      c.threads = integer();
    } else if (key == "max_iterations") {
      c.max_iterations = integer();
    } else if (key == "threshold_scan_points") {
      auto v = node.value<int64_t>();
      if (!v || *v < 0) {
        throw data::InputError(file, line, key, key + " must be a non-negative integer");
      }
      c.threshold_scan_points = static_cast<int>(*v);
    } else if (key == "staged" || key == "dic") {
      auto v = node.value<bool>();
      if (!v) throw data::InputError(file, line, key, key + " must be true or false");
      (key == "staged" ? c.staged : c.use_dic) = *v;
    } else if (key == "pre_fracture_end_us") {
      c.pre_fracture_end_s = 1e-6 * number(node, key, file);
    } else if (key == "window_start_us") {
      c.window_start_s = 1e-6 * number(node, key, file);
    } else if (key == "window_end_us") {
      c.window_end_s = 1e-6 * number(node, key, file);
    } else if (key == "channels") {
      std::vector<GaugeChannel> ch;
      for (const auto& n : strings()) ch.push_back(parse_channel(n, where(node, file)));
      c.channels = ch;
    } else if (key == "dic_loss") {
      auto v = node.value<std::string>();
      if (!v) throw data::InputError(file, line, key, "dic_loss must be a string");
      c.dic_loss = parse_loss(*v, where(node, file));
    } else if (key == "typical" || key == "fd_step") {
      const toml::table* sub = node.as_table();
      if (!sub) throw data::InputError(file, line, key, key + " must be a table");
      for (const auto& [pk, pn] : *sub) {
        const std::string pkey(pk.str());
        const int pline = static_cast<int>(pn.source().begin.line);
        const double v = number(pn, pkey, file);
        if (key == "typical") {
          c.typical.insert(parse_named_value(pkey, v, where(pn, file)));
          continue;
        }
        if (!is_known_parameter(pkey)) {
          throw data::InputError(
              file, pline, pkey,
              "fd_step." + pkey + ": a parameter name without unit (internal units) expected");
        }
        c.fd_step[pkey] = v;
      }
    } else if (key == "start" || key == "bounds") {
      const toml::table* sub = node.as_table();
      if (!sub) throw data::InputError(file, line, key, key + " must be a table");
      for (const auto& [pk, pn] : *sub) {
        const std::string pkey(pk.str());
        if (key == "start") {
          c.start.insert(parse_named_value(pkey, number(pn, pkey, file), where(pn, file)));
          continue;
        }
        const toml::array* a = pn.as_array();
        if (!a || a->size() != 2) {
          throw data::InputError(file, static_cast<int>(pn.source().begin.line), pkey,
                                 "bounds." + pkey + " must be [lower, upper]");
        }
        const auto lo = parse_named_value(pkey, number(*a->get(0), pkey, file), where(pn, file));
        const auto hi = parse_named_value(pkey, number(*a->get(1), pkey, file), where(pn, file));
        c.bounds[lo.first] = {lo.second, hi.second};
      }
    } else {
      throw data::InputError(file, line, key, "unknown key calibration." + key);
    }
  }
  return c;
}

void write_calibration(data::GroupWriter& g, const Summary& s, const Options& options) {
  g.set_attribute("termination", std::string(termination_name(s.termination)));
  g.set_attribute("converged", static_cast<std::int64_t>(s.converged() ? 1 : 0));
  g.set_attribute("message", s.message);
  g.set_attribute("simulations", static_cast<std::int64_t>(s.simulations));
  g.set_attribute("failed_simulations", static_cast<std::int64_t>(s.failed_simulations));
  g.set_attribute("simulation_budget", static_cast<std::int64_t>(options.max_simulations));
  g.set_attribute("wall_time_s", s.wall_time_s);
  g.set_attribute("initial_cost", s.initial_cost);
  g.set_attribute("final_cost", s.final_cost);
  g.set_attribute("num_residuals", static_cast<std::int64_t>(s.num_residuals));
  g.set_attribute("staged", static_cast<std::int64_t>(options.staged ? 1 : 0));

  const int n = static_cast<int>(s.parameters.size());
  std::vector<std::string> names, units, scales;
  std::vector<std::int64_t> free, identifiable;
  std::vector<double> start, lower, upper, result, sd;
  for (int i = 0; i < n; ++i) {
    const Parameter& p = s.parameters[i];
    names.push_back(p.name);
    units.push_back(p.unit);
    scales.push_back(p.scale == Scale::log ? "log" : "linear");
    free.push_back(p.free ? 1 : 0);
    start.push_back(s.start[i].value);
    lower.push_back(p.lower);
    upper.push_back(p.upper);
    result.push_back(p.value);
    double e = NAN;
    std::int64_t ident = p.free ? 0 : 1;
    for (std::size_t j = 0; j < s.free_names.size(); ++j) {
      if (s.free_names[j] != p.name || !s.uncertainty.computed) continue;
      e = s.uncertainty.sd[j];
      ident = s.uncertainty.identifiable[j] ? 1 : 0;
    }
    sd.push_back(e);
    identifiable.push_back(ident);
  }
  data::GroupWriter pg = g.subgroup("parameters");
  pg.write_strings("name", names);
  pg.write_strings("unit", units);
  pg.write_strings("scale", scales);
  pg.write("free", free, "1");
  pg.write("start", start, "see unit");
  pg.write("lower", lower, "see unit");
  pg.write("upper", upper, "see unit");
  pg.write("result", result, "see unit");
  pg.write("sd", sd, "see unit");
  pg.write("identifiable", identifiable, "1");

  const int nf = static_cast<int>(s.free_names.size());
  data::GroupWriter ug = g.subgroup("uncertainty");
  ug.set_attribute("computed", static_cast<std::int64_t>(s.uncertainty.computed ? 1 : 0));
  ug.set_attribute("message", s.uncertainty.message);
  ug.set_attribute("residual_scale", s.uncertainty.residual_scale);
  ug.set_attribute("reduced_chi_square", s.uncertainty.reduced_chi_square);
  ug.set_attribute("model_error_detected",
                   static_cast<std::int64_t>(s.uncertainty.model_error_detected ? 1 : 0));
  ug.set_attribute("model_error_scale", s.uncertainty.model_error_scale);
  ug.set_attribute("consistency_chi_square", s.uncertainty.consistency_chi_square);
  ug.set_attribute("consistency_dof", static_cast<std::int64_t>(s.uncertainty.consistency_dof));
  ug.set_attribute("consistency_threshold", s.uncertainty.consistency_threshold);
  ug.write_strings("free_names", s.free_names);
  data::RowMatrixXd cov = data::RowMatrixXd::Constant(nf, nf, NAN), cor = cov;
  if (s.uncertainty.computed) {
    for (int i = 0; i < nf; ++i) {
      for (int j = 0; j < nf; ++j) {
        cov(i, j) = s.uncertainty.covariance[i][j];
        cor(i, j) = s.uncertainty.correlation[i][j];
      }
    }
  }
  ug.write("covariance", cov, "see unit");
  ug.write("correlation", cor, "1");
  ug.write("singular_values", s.uncertainty.singular_values, "1");
  const int nv = static_cast<int>(s.uncertainty.singular_vectors.size());
  data::RowMatrixXd vectors(nv, nv);
  for (int i = 0; i < nv; ++i) {
    for (int k = 0; k < nv; ++k) vectors(i, k) = s.uncertainty.singular_vectors[i][k];
  }
  ug.write("singular_vectors", vectors, "1");
  std::vector<std::string> dirs;
  std::vector<double> dir_sv;
  for (const auto& d : s.uncertainty.unidentified) {
    dirs.push_back(d.description);
    dir_sv.push_back(d.singular_value);
  }
  ug.write_strings("unidentified_directions", dirs);
  ug.write("unidentified_singular_values", dir_sv, "1");

  // Shear envelope quantities the shot determines (DerivedQuantity), empty when no strength
  // parameter of Eq. (4) or (5) is free.
  data::GroupWriter dg = g.subgroup("derived");
  dg.set_attribute("representative_shear_pressure_Pa",
                   s.uncertainty.representative_shear_pressure_Pa);
  dg.set_attribute("shear_breaks", static_cast<std::int64_t>(s.uncertainty.shear_breaks));
  std::vector<std::string> dname, dunit, ddesc;
  std::vector<double> dvalue, dsd, dcomp, dratio, dscale;
  std::vector<std::int64_t> ddet;
  for (const auto& d : s.uncertainty.derived) {
    dname.push_back(d.name);
    dunit.push_back(d.unit);
    ddesc.push_back(d.description);
    dvalue.push_back(d.value);
    dsd.push_back(d.sd);
    dcomp.push_back(d.undetermined_component);
    dratio.push_back(d.secant_curvature_ratio);
    dscale.push_back(d.secant_scale);
    ddet.push_back(d.determined ? 1 : 0);
  }
  dg.write_strings("name", dname);
  dg.write_strings("unit", dunit);
  dg.write_strings("description", ddesc);
  dg.write("value", dvalue, "see unit");
  dg.write("sd", dsd, "see unit");
  dg.write("determined", ddet, "1");
  dg.write("undetermined_component", dcomp, "1");
  dg.write("secant_curvature_ratio", dratio, "1");
  dg.write("secant_scale", dscale, "1");

  data::GroupWriter ig = g.subgroup("iterations");
  std::vector<std::int64_t> stage, iteration, sims, accepted;
  std::vector<double> cost, wall;
  data::RowMatrixXd values(static_cast<Eigen::Index>(s.iterations.size()), nf);
  for (std::size_t k = 0; k < s.iterations.size(); ++k) {
    const IterationRecord& r = s.iterations[k];
    stage.push_back(r.stage);
    iteration.push_back(r.iteration);
    sims.push_back(r.simulations);
    accepted.push_back(r.step_accepted ? 1 : 0);
    cost.push_back(r.cost >= 1e300 ? INFINITY : r.cost);
    wall.push_back(r.wall_time_s);
    for (int j = 0; j < nf; ++j) {
      values(static_cast<Eigen::Index>(k), j) =
          j < static_cast<int>(r.values.size()) ? r.values[j] : NAN;
    }
  }
  ig.write("stage", stage, "1");
  ig.write("iteration", iteration, "1");
  ig.write("cost", cost, "1");
  ig.write("simulations", sims, "1");
  ig.write("wall_time_s", wall, "s");
  ig.write("step_accepted", accepted, "1");
  ig.write("values", values, "see unit");

  data::GroupWriter bg = g.subgroup("blocks");
  std::vector<std::string> bname;
  std::vector<std::int64_t> bcount;
  std::vector<double> bnoise, bweight, brs, brf;
  for (const auto& b : s.blocks) {
    bname.push_back(b.name);
    bcount.push_back(b.residuals);
    bnoise.push_back(b.noise_sd);
    bweight.push_back(b.weight);
    brs.push_back(b.rms_start);
    brf.push_back(b.rms_final);
  }
  bg.write_strings("name", bname);
  bg.write("residuals", bcount, "1");
  bg.write("noise_sd", bnoise, "see name");
  bg.write("weight", bweight, "1");
  bg.write("rms_start", brs, "1");
  bg.write("rms_final", brf, "1");
}

}  // namespace kolsky::calibrate
