// `kolsky pulses --batch-out DIR`: several shots of one lab in one call (docs/pulses.md). Every
// --gauges file is a shot (with --sheet all, every sheet of a workbook is); each shot runs as
// `kolsky pulses` would on it alone, with the same bars, specimen and options, and writes
// DIR/SHOT.h5 and DIR/SHOT.csv. DIR/summary.csv and DIR/summary.md list every shot; a shot that
// fails is a row with its reason, the others still run, and the command exits 2 at the end.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "kolsky/bar/worksheet.h"
#include "kolsky/data/error.h"
#include "pulses_shot.h"

namespace kolsky::pipelines::detail {
namespace {
namespace fs = std::filesystem;

struct Shot {
  std::string name, file, sheet;
};

// Letters, digits, '-', '_' and '.' kept; anything else becomes '_'.
std::string file_safe(const std::string& s) {
  std::string out;
  for (unsigned char c : s)
    out.push_back(std::isalnum(c) || c == '-' || c == '_' || c == '.' ? static_cast<char>(c) : '_');
  return out;
}

std::vector<Shot> list_shots(const PulsesOptions& a) {
  std::vector<Shot> shots;
  for (const std::string& file : a.gauges) {
    const std::string stem = file_safe(fs::path(file).stem().string());
    if (a.sheet == "all") {
      if (bar::workbook_kind(file) == bar::WorkbookKind::none)
        throw data::InputError(file, 0, "--sheet",
                               "--sheet all: " + file + " is not a workbook (.xls, .xlsx)");
      const auto names = bar::workbook_sheet_names(file);
      for (std::size_t i = 0; i < names.size(); ++i)
        shots.push_back({names.size() > 1 ? stem + "_" + file_safe(names[i]) : stem, file,
                         std::to_string(i + 1)});
    } else {
      shots.push_back({stem, file, a.sheet});
    }
  }
  std::set<std::string> seen;
  for (const Shot& s : shots)
    if (!seen.insert(s.name).second)
      throw data::InputError(s.file, 0, "--gauges",
                             "two shots would both be written as '" + s.name +
                                 "' in the batch folder; rename one of the files");
  return shots;
}

std::string num(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

PulsesSummary run_pulses_batch(const PulsesOptions& a) {
  check_pulses_options(a);
  const fs::path dir = a.batch_out;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    throw data::InputError(dir.string(), 0, "--batch-out",
                           "cannot make the batch folder " + dir.string() +
                               (ec ? " (" + ec.message() + ")" : std::string()));
  const std::vector<Shot> shots = list_shots(a);
  // No output may name an input.
  std::set<fs::path> inputs;
  for (const auto& g : a.gauges) inputs.insert(fs::weakly_canonical(g));
  for (const auto& extra : {a.scenario, a.params})
    if (!extra.empty()) inputs.insert(fs::weakly_canonical(extra));
  for (const Shot& s : shots)
    for (const char* ext : {".h5", ".csv"})
      if (inputs.count(fs::weakly_canonical(dir / (s.name + ext))))
        throw data::InputError(
            (dir / (s.name + ext)).string(), 0, "--batch-out",
            "the batch output " + (dir / (s.name + ext)).string() + " would overwrite an input");
  for (const char* name : {"summary.csv", "summary.md"})
    if (inputs.count(fs::weakly_canonical(dir / name)))
      throw data::InputError((dir / name).string(), 0, "--batch-out",
                             "the batch summary would overwrite an input");

  PulsesSummary summary;
  std::vector<PulsesShot>& rows = summary.shots;
  std::size_t failed = 0;
  for (const Shot& s : shots) {
    PulsesOptions one = a;
    one.batch_out.clear();
    one.gauges = {s.file};
    one.sheet = s.sheet;
    one.out = (dir / (s.name + ".h5")).string();
    one.csv = (dir / (s.name + ".csv")).string();
    a.callbacks.record("kolsky pulses: batch shot " + std::to_string(rows.size() + 1) + " of " +
                       std::to_string(shots.size()) + ": " + s.name);
    PulsesShot row;
    try {
      row = run_pulses_shot(one);
    } catch (const std::exception& e) {
      row.ok = false;
      row.message = e.what();
    }
    row.name = s.name;
    row.file = s.file;
    row.sheet = s.sheet;
    if (!row.ok) {
      ++failed;
      a.callbacks.say("kolsky pulses: shot " + s.name + " failed: " + row.message);
    }
    rows.push_back(std::move(row));
  }

  const std::string header =
      "shot,file,sheet,status,samples,sample_interval_us,peak_stress_MPa,strain_at_peak,"
      "time_at_peak_us,mean_strain_rate_per_s,mean_abs_equilibrium,warnings,case_file,units,"
      "message";
  std::ostringstream csv, md;
  csv << header << "\n";
  md << "# Batch summary\n\n"
     << "| shot | file | status | samples | dt (us) | peak stress (MPa) | strain at peak | "
        "mean strain rate (1/s) | mean abs(R) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const PulsesShot& r : rows) {
    const PulsesShot& o = r;
    const auto& m = o.summary;
    csv << csv_field(r.name) << "," << csv_field(r.file) << "," << csv_field(r.sheet) << ","
        << (r.ok ? "ok" : "failed") << ",";
    if (r.ok)
      csv << o.samples << "," << num(o.sample_interval_s * 1e6, 9) << ","
          << num(m.peak_stress_Pa / 1e6, 9) << "," << num(m.strain_at_peak, 9) << ","
          << num(m.time_at_peak_s * 1e6, 9) << "," << num(m.mean_strain_rate_per_s, 9) << ","
          << num(m.mean_abs_equilibrium, 9) << "," << o.warnings << ","
          << csv_field((dir / (r.name + ".h5")).string()) << "," << csv_field(o.units) << ",";
    else
      csv << ",,,,,,,,,,";
    csv << csv_field(r.message) << "\n";
    md << "| " << r.name << " | " << fs::path(r.file).filename().string() << " | "
       << (r.ok ? "ok" : "failed: " + r.message) << " | ";
    if (r.ok)
      md << o.samples << " | " << num(o.sample_interval_s * 1e6, 4) << " | "
         << num(m.peak_stress_Pa / 1e6, 4) << " | " << num(m.strain_at_peak, 4) << " | "
         << num(m.mean_strain_rate_per_s, 4) << " | " << num(m.mean_abs_equilibrium, 3) << " |\n";
    else
      md << " | | | | | |\n";
  }
  for (const auto& [name, text] :
       {std::pair{"summary.csv", csv.str()}, std::pair{"summary.md", md.str()}}) {
    const fs::path path = dir / name;
    const fs::path tmp = dir / (std::string(name) + ".tmp");
    {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      out.flush();
      if (!out) throw std::runtime_error("cannot write " + tmp.string());
    }
    fs::rename(tmp, path);
  }
  summary.batch_summary_csv = dir / "summary.csv";
  summary.batch_summary_md = dir / "summary.md";
  a.callbacks.record("kolsky pulses: batch of " + std::to_string(shots.size()) + " shots, " +
                     std::to_string(shots.size() - failed) + " processed, " +
                     std::to_string(failed) + " failed; wrote " +
                     summary.batch_summary_csv.string() + " and " +
                     summary.batch_summary_md.string());
  summary.termination = failed > 0 ? StageTermination::failed : StageTermination::finished;
  summary.message = failed > 0 ? std::to_string(failed) + " of " + std::to_string(shots.size()) +
                                     " shots failed (see summary.csv)"
                               : "wrote " + summary.batch_summary_csv.string();
  return summary;
}

}  // namespace kolsky::pipelines::detail
