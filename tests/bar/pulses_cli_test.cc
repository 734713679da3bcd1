// `kolsky pulses` end to end on a synthetic shot written as a scope export in volts.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kolsky/data/case_file.h"
#include "synthetic_shot.h"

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

}  // namespace
}  // namespace kolsky::bar
