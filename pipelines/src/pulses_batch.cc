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
#include <iostream>
#include <set>
#include <sstream>

#include "kolsky/bar/worksheet.h"
#include "kolsky/data/error.h"
#include "pulses_args.h"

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

std::vector<Shot> list_shots(const PulsesArgs& a) {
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

void run_pulses_batch(const PulsesArgs& a) {
  if (a.gauges.empty())
    throw data::InputError("", 0, "--gauges", "--batch-out needs --gauges files");
  if (!a.case_in.empty() || !a.out.empty() || !a.csv.empty() || !a.plot.empty())
    throw data::InputError("", 0, "--batch-out",
                           "--batch-out writes DIR/SHOT.h5 and DIR/SHOT.csv for every shot; "
                           "--out, --csv, --plot and --case do not apply");
  for (const auto& spec : a.incident_cols)
    if (spec.find('@') != std::string::npos)
      throw data::InputError("", 0, "--incident-col",
                             "--batch-out: every --gauges file is a shot; 'COL@FILE' does not "
                             "apply");
  for (const auto& spec : a.transmitted_cols)
    if (spec.find('@') != std::string::npos)
      throw data::InputError("", 0, "--transmitted-col",
                             "--batch-out: every --gauges file is a shot; 'COL@FILE' does not "
                             "apply");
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

  struct Row {
    Shot shot;
    bool ok = false;
    std::string message;
    ShotOutcome outcome;
  };
  std::vector<Row> rows;
  std::size_t failed = 0;
  for (const Shot& s : shots) {
    PulsesArgs one = a;
    one.batch_out.clear();
    one.gauges = {s.file};
    one.sheet = s.sheet;
    one.out = (dir / (s.name + ".h5")).string();
    one.csv = (dir / (s.name + ".csv")).string();
    Row row;
    row.shot = s;
    std::cout << "kolsky pulses: batch shot " << rows.size() + 1 << " of " << shots.size() << ": "
              << s.name << "\n";
    try {
      row.outcome = run_pulses_shot(one);
      row.ok = true;
    } catch (const std::exception& e) {
      row.message = e.what();
      ++failed;
      std::cerr << "kolsky pulses: shot " << s.name << " failed: " << e.what() << "\n";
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
  for (const Row& r : rows) {
    const auto& o = r.outcome;
    const auto& m = o.summary;
    csv << csv_field(r.shot.name) << "," << csv_field(r.shot.file) << "," << csv_field(r.shot.sheet)
        << "," << (r.ok ? "ok" : "failed") << ",";
    if (r.ok)
      csv << o.samples << "," << num(o.sample_interval_s * 1e6, 9) << ","
          << num(m.peak_stress_Pa / 1e6, 9) << "," << num(m.strain_at_peak, 9) << ","
          << num(m.time_at_peak_s * 1e6, 9) << "," << num(m.mean_strain_rate_per_s, 9) << ","
          << num(m.mean_abs_equilibrium, 9) << "," << o.warnings << ","
          << csv_field((dir / (r.shot.name + ".h5")).string()) << "," << csv_field(o.units) << ",";
    else
      csv << ",,,,,,,,,,";
    csv << csv_field(r.message) << "\n";
    md << "| " << r.shot.name << " | " << fs::path(r.shot.file).filename().string() << " | "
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
  std::cout << "kolsky pulses: batch of " << shots.size() << " shots, " << shots.size() - failed
            << " processed, " << failed << " failed; wrote " << (dir / "summary.csv").string()
            << " and " << (dir / "summary.md").string() << "\n";
  if (failed > 0)
    throw data::InputError(dir.string(), 0, "",
                           std::to_string(failed) + " of " + std::to_string(shots.size()) +
                               " shots failed (see summary.csv)");
}

}  // namespace kolsky::pipelines::detail
