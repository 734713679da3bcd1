// Derived quantities against closed forms: HEL relations, Eq. (4), Eq. (5), Eq. (6), pulses,
// bar wave speed, and geometry tests.
#include <gtest/gtest.h>

#include <cmath>

#include "kolsky/data/bars.h"
#include "kolsky/data/geometry.h"
#include "kolsky/data/loading.h"
#include "kolsky/data/material.h"
#include "kolsky/data/units.h"

namespace kolsky::data {
namespace {
constexpr double kTight = 1e-12;

TEST(Material, HelRelationsFollowUniaxialStrain) {
  // Uniaxial strain: sigma_y = sigma_x nu / (1 - nu); P = (sigma_x + 2 sigma_y) / 3.
  const double hel = 4.5e9, nu = 0.22;
  const double lateral = hel * nu / (1.0 - nu);
  EXPECT_NEAR(hel_pressure_Pa(hel, nu), (hel + 2.0 * lateral) / 3.0, hel * kTight);
  EXPECT_NEAR(hel_shear_stress_Pa(hel, nu), 0.5 * (hel - lateral), hel * kTight);
}

TEST(Material, ShearStrengthByEq4AndEq5) {
  Material m;
  m.youngs_modulus_Pa = 44.9e9;
  m.poisson_ratio = 0.22;
  m.strength = LinearPressureStrength{30e6, 0.5};
  EXPECT_NEAR(shear_strength_Pa(m, 100e6), 80e6, 1e-3);
  ExtendedMohrCoulombStrength emc{1.15, -1.06, 1.78, 4.5e9};
  m.strength = emc;
  const double p_hel = hel_pressure_Pa(emc.hel_Pa, m.poisson_ratio);
  const double tau_hel = hel_shear_stress_Pa(emc.hel_Pa, m.poisson_ratio);
  EXPECT_NEAR(shear_strength_Pa(m, 0.0), tau_hel * (1.15 - 1.06), 1e-3);
  EXPECT_NEAR(shear_strength_Pa(m, p_hel), tau_hel * (1.15 - 1.06 * std::exp(-1.78)), 1e-3);
  EXPECT_NEAR(m.bulk_modulus_Pa(), 44.9e9 / (3.0 * (1.0 - 0.44)), 1.0);
  EXPECT_NEAR(eos_pressure_Pa(m, 1e-3), m.bulk_modulus_Pa() * 1e-3, 1e-3);
}

TEST(Loading, HalfSineAndTrapezoidAndTable) {
  IncidentPulse p;
  p.peak_Pa = 100e6;
  p.duration_s = 400e-6;
  EXPECT_NEAR(p.stress_Pa(200e-6), 100e6, 1e-6);
  EXPECT_NEAR(p.stress_Pa(100e-6), 100e6 * std::sqrt(0.5), 1e-6);
  EXPECT_EQ(p.stress_Pa(-1e-6), 0.0);
  EXPECT_EQ(p.stress_Pa(401e-6), 0.0);
  p.shape = PulseShape::trapezoid;
  p.rise_s = 50e-6;
  EXPECT_NEAR(p.stress_Pa(25e-6), 50e6, 1e-6);
  EXPECT_NEAR(p.stress_Pa(300e-6), 100e6, 1e-6);
  EXPECT_NEAR(p.stress_Pa(375e-6), 50e6, 1e-6);
  p.shape = PulseShape::table;
  p.table_time_s = {0.0, 1e-5, 3e-5};
  p.table_stress_Pa = {0.0, 10e6, 30e6};
  EXPECT_NEAR(p.stress_Pa(2e-5), 20e6, 1e-6);
  EXPECT_EQ(p.end_s(), 3e-5);
}

TEST(Bars, WaveSpeedAndImpedance) {
  Bar b;
  b.youngs_modulus_Pa = 210e9;
  b.density_kg_m3 = 7800;
  b.diameter_m = 0.075;
  EXPECT_NEAR(b.wave_speed_m_s(), std::sqrt(210e9 / 7800.0), 1e-9);
  EXPECT_NEAR(b.impedance_kg_s(), 7800 * b.wave_speed_m_s() * units::pi * 0.075 * 0.075 / 4, 1e-6);
}

TEST(Geometry, InsideTestsAndPolygonsAgree) {
  Specimen s;
  s.outline.diameter_m = 0.075;
  SlotFlaw slot{"slot", {0.01, 0.0}, 0.015, 0.001, 60.0 * units::deg, SlotEnds::rounded};
  EllipseFlaw hole{"hole", {-0.01, 0.0}, 0.010, 0.006, 0.0};
  s.flaws = {slot, hole};
  // Along the slot's axis: inside up to the tip, outside past it.
  const double c = std::cos(slot.angle_rad), sn = std::sin(slot.angle_rad);
  EXPECT_FALSE(inside_material(s, {0.01 + 0.0074 * c, 0.0074 * sn}));
  EXPECT_TRUE(inside_material(s, {0.01 + 0.0076 * c, 0.0076 * sn}));
  EXPECT_FALSE(inside_material(s, {-0.01 + 0.0049, 0.0}));
  EXPECT_TRUE(inside_material(s, {-0.01 + 0.0051, 0.0}));
  EXPECT_TRUE(inside_material(s, {-0.01, 0.0031}));
  EXPECT_FALSE(inside_material(s, {0.0376, 0.0}));
  // Polygon area converges to the exact area.
  const auto poly = flaw_polygon(hole, 1e-6);
  double area = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area += 0.5 * (a.x * b.y - b.x * a.y);
  }
  EXPECT_NEAR(area, units::pi * 0.005 * 0.003, 1e-3 * units::pi * 0.005 * 0.003);
  EXPECT_FALSE(polygons_intersect(flaw_polygon(slot, 1e-5), poly));
  EllipseFlaw near_hole = hole;
  near_hole.centre_m = {0.0, 0.0};
  EXPECT_TRUE(polygons_intersect(flaw_polygon(near_hole, 1e-5), poly));
  // Area of the specimen = disc - flaws.
  const double slot_area = (0.015 - 0.001) * 0.001 + units::pi * 0.0005 * 0.0005;
  EXPECT_NEAR(s.area_m2(), units::pi * 0.0375 * 0.0375 - slot_area - units::pi * 0.005 * 0.003,
              kTight);
}

}  // namespace
}  // namespace kolsky::data
