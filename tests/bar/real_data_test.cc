// The real shots in ../shared/data/real (docs/validation.md), read as they are and
// processed end to end. Expected values are physical plausibility bounds from the literature
// (flow stress of annealed copper, strength of PMMA), not numbers taken from a previous run.
#include <gtest/gtest.h>

#include <filesystem>

#include "kolsky/bar/gauge_record.h"
#include "kolsky/bar/pulse_analysis.h"
#include "kolsky/bar/sources.h"

namespace kolsky::bar {
namespace {
const std::filesystem::path kReal = std::filesystem::path(KOLSKY_SHARED_DATA_DIR) / "real";

GaugeStrains strains(const GaugeTable& inc, std::size_t ci, const GaugeTable& tra, std::size_t ct,
                     const data::BarSetup& bars) {
  GaugeStrains g;
  g.start_s = inc.time_s.front();
  g.dt_s = inc.dt_s;
  const double ki = strain_per_volt(bars.incident.gauge, "incident");
  const double kt = strain_per_volt(bars.transmitted.gauge, "transmitted");
  for (double v : inc.columns[ci]) g.incident.push_back(v * ki);
  for (double v : tra.columns[ct]) g.transmitted.push_back(v * kt);
  return g;
}

TEST(RealData, LanlCopperCompression) {
  const auto raw = kReal / "lanl-hoppybar/LANLstandard/Cu/20061201_1148HE_CuOFE_273K.raw";
  if (!std::filesystem::exists(raw)) GTEST_SKIP() << "no " << raw;
  TableOptions o;
  o.layout = TableLayout::lanl_raw;
  TableRequest req;
  req.columns = {"Incident/Reflected Waveform", "Transmitted Waveform"};
  const GaugeTable t = read_gauge_table(raw, req, o);
  EXPECT_EQ(t.columns[0].size(), 5000u);
  EXPECT_DOUBLE_EQ(t.dt_s, 1e-7);
  const SourceSetup s = lanl_setup(read_key_values(raw), raw.string());
  // The header's quirks, made visible.
  EXPECT_TRUE(has_warning(s.warnings, "density_units"));
  EXPECT_TRUE(has_warning(s.warnings, "gain_mismatch"));
  EXPECT_NEAR(s.bars.incident.density_kg_m3, 4416.0, 1e-9);
  EXPECT_NEAR(s.bars.incident.wave_speed_m_s(), 4975.0, 1.0);  // the sheet's rod sound speed
  ASSERT_TRUE(s.specimen && s.polarity);
  EXPECT_EQ(*s.polarity, Polarity::compression);
  PulseOptions opt;
  opt.polarity = *s.polarity;
  const PulseResult r = analyze_pulses(s.bars, *s.specimen, strains(t, 0, t, 1, s.bars), opt);
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  // Annealed OFE copper at a few thousand per second: flow stress 150-400 MPa at 10-30 %
  // strain (Follansbee and Kocks 1988); the shot's own velocity and length bound the strain.
  EXPECT_GT(r.summary.peak_stress_Pa, 150e6);
  EXPECT_LT(r.summary.peak_stress_Pa, 400e6);
  EXPECT_GT(r.summary.strain_at_peak, 0.05);
  EXPECT_LT(r.summary.strain_at_peak, 0.4);
  EXPECT_GT(r.summary.mean_strain_rate_per_s, 1000.0);
  EXPECT_LT(r.summary.mean_strain_rate_per_s, 10000.0);
}

TEST(RealData, MiniKolskyPmmaCompression) {
  const auto dir = kReal / "lanl-hoppybar/mini-Kolsky/PMMA-13";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  TableRequest req;
  req.time_column = "4";
  req.columns = {"5"};
  std::vector<GaugeTable> ch;
  for (int k = 1; k <= 4; ++k)
    ch.push_back(
        read_gauge_table(dir / ("180303_171828_Ch" + std::to_string(k) + ".csv"), req, {}));
  EXPECT_NEAR(ch[0].dt_s, 8e-9, 1e-15);
  EXPECT_EQ(ch[0].metadata.at("Sample Interval"), "8.00000000e-009");
  const SourceSetup s = lanl_setup(read_key_values(dir / "PMMA_13_Input.dat"), "PMMA_13_Input.dat");
  EXPECT_NEAR(s.bars.incident.density_kg_m3, 2810.0, 1e-9);
  GaugeStrains g;
  g.start_s = ch[0].time_s.front();
  g.dt_s = ch[0].dt_s;
  const double ki = strain_per_volt(s.bars.incident.gauge, "i"),
               kt = strain_per_volt(s.bars.transmitted.gauge, "t");
  const auto inc = average_channels({ch[0].columns[0], ch[1].columns[0]});
  const auto tra = average_channels({ch[2].columns[0], ch[3].columns[0]});
  for (double v : inc) g.incident.push_back(v * ki);
  for (double v : tra) g.transmitted.push_back(v * kt);
  PulseOptions opt;
  opt.polarity = Polarity::compression;
  const PulseResult r = analyze_pulses(s.bars, *s.specimen, g, opt);
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  // PMMA at 10^3-10^4 /s: compressive strength 150-300 MPa, reached at a few % strain.
  EXPECT_GT(r.summary.peak_stress_Pa, 120e6);
  EXPECT_LT(r.summary.peak_stress_Pa, 300e6);
  EXPECT_GT(r.summary.strain_at_peak, 0.01);
  EXPECT_LT(r.summary.strain_at_peak, 0.15);
}

TEST(RealData, SurePulseTensionReadAndProcessed) {
  const auto txt =
      kReal / "surepulse/tension-rectangular/20141211-EXP-004-12INCH-185PSI-100.53FPS.txt";
  if (!std::filesystem::exists(txt)) GTEST_SKIP() << "no " << txt;
  TableRequest req;
  req.time_column = "1";
  req.columns = {"2", "3"};
  const GaugeTable t = read_gauge_table(txt, req, {});
  EXPECT_TRUE(has_warning(t.warnings, "time_unit_from_header"));   // "Time(μs)"
  EXPECT_TRUE(has_warning(t.warnings, "trailing_lines_ignored"));  // a section after DATA
  EXPECT_NEAR(t.dt_s, 50e-9, 1e-12);
  const SourceSetup s = surepulse_setup(read_key_values(txt), txt.string());
  EXPECT_TRUE(has_warning(s.warnings, "modulus_units"));
  EXPECT_NEAR(s.bars.incident.youngs_modulus_Pa, 28e6 * 6894.757, 1e6);
  EXPECT_NEAR(s.bars.incident.gauge_distance_m, 36 * 0.0254, 1e-12);
  ASSERT_TRUE(s.polarity);
  EXPECT_EQ(*s.polarity, Polarity::tension);
  PulseOptions opt;
  opt.polarity = *s.polarity;
  const PulseResult r = analyze_pulses(s.bars, *s.specimen, strains(t, 0, t, 1, s.bars), opt);
  ASSERT_EQ(r.termination, PulseTermination::success) << r.message;
  EXPECT_EQ(r.summary.mode, TestMode::tension);
  // The sheet's 36 in gauge distance does not match the record's timing: said, not hidden.
  EXPECT_TRUE(has_warning(r.warnings, "reflected_timing"));
  // Tension: the transmitted (back-face) stress is tensile, i.e. negative.
  double back = 0.0;
  for (double v : r.histories.stress_1wave_Pa) back = std::min(back, v);
  EXPECT_LT(back, -100e6);
}

}  // namespace
}  // namespace kolsky::bar
