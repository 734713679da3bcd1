// `kolsky pulses` end to end on a synthetic shot written as a scope export in volts, and the
// same analysis from a record stored in a case file (--case, --gauges-from).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kolsky/data/case_file.h"
#include "kolsky/data/scenario.h"
#include "synthetic_shot.h"
#include "test_support.h"

namespace kolsky::bar {
namespace {
namespace fs = std::filesystem;

constexpr double kStrainPerVolt = 1e-3;  // the export's calibration

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("kolsky_pulses_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args, const fs::path& log) {
  const std::string cmd =
      std::string(KOLSKY_BINARY) + " pulses " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(PulsesCommand, SyntheticShotToCaseCsvAndPlot) {
  const fs::path dir = temp_dir();
  const auto bars = testing::steel_bars();
  const SpecimenSection spec = cylinder_section(0.010, 0.005);
  const auto shot = testing::quasi_static_shot(
      bars, spec, [](double e) { return 5e9 * e; },
      [](double t) { return testing::trapezoid(t, 5e-4, 20e-6, 150e-6); }, 900e-6, 0.02e-6);
  const GaugeStrains g = testing::record(bars, shot, -300e-6, 900e-6, 0.2e-6, 2e-5, 0.0, 5e-7, 3);
  {
    std::ofstream out(dir / "shot.csv", std::ios::binary);
    out << "Model,TDS\xb5 2024\r\nSample Interval,2e-07\r\n\r\nTime (us),CH1 (V),CH2 (V)\r\n";
    out.precision(10);
    for (std::size_t k = 0; k < g.incident.size(); ++k)
      out << (g.start_s + k * g.dt_s) * 1e6 << "," << g.incident[k] / kStrainPerVolt << ","
          << g.transmitted[k] / kStrainPerVolt << "\r\n";
  }
  const std::string common =
      "--gauges " + (dir / "shot.csv").string() +
      " --time-col 'Time (us)' --incident-col 'CH1 (V)' --transmitted-col 3@1 --strain-per-volt "
      "1e-3"
      " --bar-diameter-mm 20 --bar-modulus-GPa 200 --bar-density-kg_m3 7850 --gauge-incident-mm 600"
      " --gauge-transmitted-mm 400 --specimen-diameter-mm 10 --specimen-length-mm 5";
  const fs::path h5 = dir / "case.h5", csv = dir / "out.csv", svg = dir / "out.svg";
  ASSERT_EQ(
      run(common + " --out " + h5.string() + " --csv " + csv.string() + " --plot " + svg.string(),
          dir / "log.txt"),
      0)
      << slurp(dir / "log.txt");
  const std::string log = slurp(dir / "log.txt");
  EXPECT_NE(log.find("compression positive"), std::string::npos) << log;  // convention stated
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  for (const char* c : {"time_s", "eps_i", "eps_r", "eps_t", "force_front_N", "force_back_N",
                        "stress_Pa", "strain", "strain_rate_per_s", "equilibrium"})
    EXPECT_NE(("," + header + ",").find(std::string(",") + c + ","), std::string::npos) << c;
  const data::CaseReader reader(h5);
  EXPECT_EQ(reader.unit("/experiment/pulses/stress_Pa"), "Pa");
  EXPECT_EQ(reader.unit("/experiment/gauges/time_s"), "s");
  EXPECT_EQ(reader.unit("/experiment/gauges/incident_signal"), "V");
  const double peak = reader.attribute_double("/experiment/pulses", "peak_stress_Pa");
  double truth = 0.0;
  for (double s : shot.truth.stress) truth = std::max(truth, s);
  EXPECT_NEAR(peak, truth, 0.01 * truth);
  EXPECT_NE(
      reader.attribute_string("/experiment/pulses", "sign_convention").find("compression positive"),
      std::string::npos);
  EXPECT_NE(slurp(svg).find("<polyline"), std::string::npos);

  // Bad input: a missing column fails with the file and the column named, non-zero exit.
  const std::string bad = common;
  const int rc =
      run("--gauges " + (dir / "shot.csv").string() +
              " --time-col 'Time (us)' --incident-col CH9 --transmitted-col 3"
              " --strain-per-volt 1e-3 --bar-diameter-mm 20 --bar-modulus-GPa 200"
              " --bar-density-kg_m3 7850 --gauge-incident-mm 600 --gauge-transmitted-mm 400"
              " --specimen-diameter-mm 10 --specimen-length-mm 5 --out " +
              (dir / "bad.h5").string(),
          dir / "bad.txt");
  EXPECT_NE(rc, 0);
  const std::string msg = slurp(dir / "bad.txt");
  EXPECT_NE(msg.find("CH9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("shot.csv"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  fs::remove_all(dir);
}

// --- From the case file --------------------------------------------------------------------

// Numbers of a `kolsky pulses` CSV (header skipped).
std::vector<std::vector<double>> read_csv_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

// The analyses from the CSV and from the case file agree to the CSV's printed precision
// (10 significant digits): the same strains reach the same code. Per column, relative to the
// column's largest magnitude.
constexpr double kSameResult = 1e-8;

void expect_same_csv(const fs::path& a, const fs::path& b) {
  const auto ra = read_csv_rows(a), rb = read_csv_rows(b);
  ASSERT_EQ(ra.size(), rb.size()) << a << " vs " << b;
  ASSERT_FALSE(ra.empty());
  for (std::size_t c = 0; c < ra.front().size(); ++c) {
    double scale = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < ra.size(); ++k) {
      ASSERT_EQ(ra[k].size(), rb[k].size());
      scale = std::max(scale, std::abs(ra[k][c]));
      diff = std::max(diff, std::abs(ra[k][c] - rb[k][c]));
    }
    EXPECT_LE(diff, kSameResult * scale) << "column " << c << " of " << b;
  }
}

// A Brazilian shot on the study's setup (75 mm bars, gauges 1 m from the faces, granite disc)
// from 1D theory, recorded in the gauge sense with offsets and noise, written as kolsky synth
// writes its gauges.csv (time_s, incident_strain, transmitted_strain).
struct StudyShot {
  data::Scenario scenario;
  GaugeStrains gauges;
  std::vector<double> time_s;
  double peak_stress_Pa = 0.0;  // the specimen's true peak (compression positive)
};

StudyShot study_shot(const fs::path& csv) {
  StudyShot s;
  s.scenario = data::load_scenario(kolsky::testing::scenario_dir() / "study" / "granite-disc.toml");
  const SpecimenSection spec = specimen_section(s.scenario.specimen);
  const auto shot = testing::quasi_static_shot(
      s.scenario.bars, spec, [](double e) { return 44.9e9 * e; },
      [](double t) { return testing::trapezoid(t, 2e-4, 30e-6, 100e-6); }, 1300e-6, 0.05e-6);
  // The incident front passes the gauge (1 m out) at -193 us: the record starts well before.
  s.gauges = testing::record(s.scenario.bars, shot, -450e-6, 1000e-6, 0.5e-6, 3e-5, -2e-5, 1e-6, 5);
  for (double v : shot.truth.stress) s.peak_stress_Pa = std::max(s.peak_stress_Pa, v);
  for (std::size_t k = 0; k < s.gauges.incident.size(); ++k)
    s.time_s.push_back(s.gauges.start_s + static_cast<double>(k) * s.gauges.dt_s);
  std::ofstream out(csv);
  out << "time_s,incident_strain,transmitted_strain\n";
  out.precision(17);
  for (std::size_t k = 0; k < s.time_s.size(); ++k)
    out << s.time_s[k] << "," << s.gauges.incident[k] << "," << s.gauges.transmitted[k] << "\n";
  return s;
}

TEST(PulsesCommand, FromCaseFileSameAsFromCsv) {
  kolsky::testing::ScratchDir dir("pulses-case");
  const fs::path shot_csv = dir / "gauges.csv";
  const StudyShot shot = study_shot(shot_csv);
  const std::string scenario =
      (kolsky::testing::scenario_dir() / "study" / "granite-disc.toml").string();

  // Reference: the text record.
  const fs::path ref_h5 = dir / "ref.h5", ref_csv = dir / "ref.csv";
  auto r = kolsky::testing::run_kolsky(
      "pulses --gauges " + shot_csv.string() + " --scenario " + scenario +
      " --time-col time_s --incident-col incident_strain --transmitted-col transmitted_strain"
      " --signal strain --out " +
      ref_h5.string() + " --csv " + ref_csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // 1. /experiment/gauges as `kolsky pulses` stored it: analysed again, left as it was.
  std::vector<double> stored_before;
  {
    const data::CaseReader reader(ref_h5);
    stored_before = reader.read_vector("/experiment/gauges/incident_strain");
  }
  const fs::path again_csv = dir / "again.csv";
  r = kolsky::testing::run_kolsky("pulses --case " + ref_h5.string() +
                                  " --gauges-from experiment --scenario " + scenario + " --csv " +
                                  again_csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_csv(ref_csv, again_csv);
  {
    const data::CaseReader reader(ref_h5);
    EXPECT_EQ(reader.read_vector("/experiment/gauges/incident_strain"), stored_before);
    EXPECT_EQ(reader.attribute_string("/experiment/pulses", "gauges_group"), "/experiment/gauges");
  }

  // 2. kolsky synth's layout, bars and specimen from the case file's /setup (no --scenario).
  const fs::path synth_h5 = dir / "synth.h5", synth_csv = dir / "synth.csv";
  data::write_setup(synth_h5, shot.scenario);
  data::update_case_file(synth_h5, "/experiment/synthetic", [&](data::GroupWriter& w) {
    w.write("gauge_time", shot.time_s, "s");
    w.write("incident_gauge", shot.gauges.incident, "1");
    w.write("transmitted_gauge", shot.gauges.transmitted, "1");
  });
  r = kolsky::testing::run_kolsky("pulses --case " + synth_h5.string() +
                                  " --gauges-from synthetic --csv " + synth_csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(synth_h5.string() + ":/setup"), std::string::npos) << r.output;
  expect_same_csv(ref_csv, synth_csv);
  {
    const data::CaseReader reader(synth_h5);
    EXPECT_EQ(reader.read_vector("/experiment/synthetic/incident_gauge"), shot.gauges.incident);
    EXPECT_TRUE(reader.exists("/setup/scenario_toml"));
    EXPECT_FALSE(reader.exists("/experiment/gauges"));  // nothing written but the pulses
    EXPECT_EQ(reader.attribute_string("/experiment/pulses", "gauges_group"),
              "/experiment/synthetic");
    const double peak = reader.attribute_double("/experiment/pulses", "peak_stress_Pa");
    const data::CaseReader ref(ref_h5);
    EXPECT_DOUBLE_EQ(peak, ref.attribute_double("/experiment/pulses", "peak_stress_Pa"));
    EXPECT_NEAR(peak, shot.peak_stress_Pa, 0.01 * shot.peak_stress_Pa);  // issue 3: 1 % of peak
  }

  // 3. The solver's layout (/simulation/gauges), into a case file holding other groups.
  const fs::path sim_h5 = dir / "sim.h5", sim_csv = dir / "sim.csv";
  data::update_case_file(sim_h5, "/simulation", [&](data::GroupWriter& w) {
    data::GroupWriter g = w.subgroup("gauges");
    g.write("time", shot.time_s, "s");
    g.write("incident", shot.gauges.incident, "1");
    g.write("transmitted", shot.gauges.transmitted, "1");
    g.set_attribute("sign", std::string("gauge sense: tension positive"));
  });
  r = kolsky::testing::run_kolsky("pulses --case " + sim_h5.string() +
                                  " --gauges-from simulation --scenario " + scenario + " --csv " +
                                  sim_csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_csv(ref_csv, sim_csv);
  const data::CaseReader reader(sim_h5);
  EXPECT_EQ(reader.read_vector("/simulation/gauges/transmitted"), shot.gauges.transmitted);
}

TEST(PulsesCommand, FromCaseFileBadInput) {
  kolsky::testing::ScratchDir dir("pulses-case-bad");
  const StudyShot shot = study_shot(dir / "gauges.csv");
  const fs::path h5 = dir / "case.h5";
  data::update_case_file(h5, "/experiment/synthetic", [&](data::GroupWriter& w) {
    w.write("gauge_time", shot.time_s, "s");
    w.write("incident_gauge", shot.gauges.incident, "1");
    w.write("transmitted_gauge", shot.gauges.transmitted, "1");
  });
  const std::string before = kolsky::testing::read_text_file(h5);

  // No such group: exit 3 (CaseFileError), naming the file and the group.
  auto r = kolsky::testing::run_kolsky(
      "pulses --case " + h5.string() + " --gauges-from simulation --scenario " +
      (kolsky::testing::scenario_dir() / "study" / "granite-disc.toml").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(h5.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/simulation/gauges"), std::string::npos) << r.output;

  // No /setup and no --scenario: exit 3 naming /setup/scenario_toml.
  r = kolsky::testing::run_kolsky("pulses --case " + h5.string() + " --gauges-from synthetic");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("/setup/scenario_toml"), std::string::npos) << r.output;

  // No such case file: exit 3.
  r = kolsky::testing::run_kolsky("pulses --case " + (dir / "none.h5").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("none.h5"), std::string::npos) << r.output;

  // --case and --gauges together, or --out naming another file: bad flags, exit 2.
  r = kolsky::testing::run_kolsky("pulses --case " + h5.string() + " --gauges " +
                                  (dir / "gauges.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = kolsky::testing::run_kolsky("pulses --case " + h5.string() + " --out " +
                                  (dir / "other.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("other.h5"), std::string::npos) << r.output;

  // A failed run leaves the case file as it was.
  EXPECT_EQ(kolsky::testing::read_text_file(h5), before);
  EXPECT_FALSE(fs::exists(dir / "other.h5"));
}

}  // namespace
}  // namespace kolsky::bar
