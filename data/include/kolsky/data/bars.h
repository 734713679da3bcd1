#pragma once
// Bars and strain gauges of a split Hopkinson (Kolsky) bar. SI units.
// Conventions (docs/conventions.md): x runs from the incident bar toward the transmitted bar;
// compression is positive in stresses, forces and strains of the bars.
#include <string>

namespace kolsky::data {

enum class BridgeType { quarter, half, full };

// How a gauge's voltage becomes strain. Either a single strain_per_volt factor, or a bridge:
// strain = V * bridge_factor / (gauge_factor * excitation * gain), bridge_factor 4 (quarter),
// 2 (half), 1 (full).
struct GaugeCircuit {
  double strain_per_volt = 0.0;  // used when > 0
  double gauge_factor = 2.0;
  BridgeType bridge = BridgeType::quarter;
  double excitation_V = 0.0;
  double amplifier_gain = 1.0;
};

struct Bar {
  std::string material = "steel";
  double length_m = 0.0;
  double diameter_m = 0.0;
  double youngs_modulus_Pa = 0.0;
  double poisson_ratio = 0.0;
  double density_kg_m3 = 0.0;
  // Distance from the strain gauge to the bar's face that touches the specimen.
  double gauge_distance_m = 0.0;
  GaugeCircuit gauge;

  double area_m2() const;
  double wave_speed_m_s() const;  // C_b = sqrt(E / rho)
  double impedance_kg_s() const;  // rho C_b A
};

struct BarSetup {
  Bar incident;
  Bar transmitted;
};

}  // namespace kolsky::data
