#pragma once
// The calibrator's view of a simulation (docs/calibration.md). A ForwardModel turns named
// simulation parameters into a SimulatedShot, which answers gauge and displacement queries at
// any time; failure (diverged run, NaN) is a status, never an exception or a NaN value.
//
// Conventions (docs/conventions.md): specimen frame with x from the incident toward the
// transmitted bar, y across; t = 0 when the incident front reaches the incident face (the
// face clock of /experiment/pulses); bar strains compression positive.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kolsky/calibrate/parameters.h"

namespace kolsky::calibrate {

// Springs broken in a run, by the mode of the break (solver breaking_mode: tension first, then
// shear by Eq. 4 or 5), with the time of the first break of each mode.
struct FractureRecord {
  int tension = 0;
  int shear = 0;
  std::optional<double> first_tension_s, first_shear_s;
  // Pressure (Eq. 6, compression positive) of every shear break, in time order, and the P_HEL
  // of the run's Eq. (5) envelope (0 for Eq. 4): the range of the envelope the shot samples.
  std::vector<double> shear_pressures_Pa;
  double envelope_pressure_scale_Pa = 0.0;
  // tau_HEL of the run's Eq. (5) envelope (0 for Eq. 4): its stress scale.
  double envelope_stress_scale_Pa = 0.0;
};

enum class GaugeChannel {
  incident,     // eps_i at the incident face (strain)
  reflected,    // eps_r at the incident face (strain)
  transmitted,  // eps_t at the transmitted face (strain)
  stress,       // specimen stress of Eq. (11), (F_1 + F_2) / (2 A_s) (Pa)
};
const char* channel_name(GaugeChannel channel);

class SimulatedShot {
 public:
  virtual ~SimulatedShot() = default;
  // Value of `channel` at face-clock time t; zero before the pulse, held after the end.
  virtual double gauge(GaugeChannel channel, double time_s) const = 0;
  // Displacement (m) at time t of the material point whose reference position in the
  // specimen frame is (x, y); defined everywhere (extrapolated from the nearest material).
  virtual void displacement(double x_m, double y_m, double time_s, double* ux_m,
                            double* uy_m) const = 0;
  // Time of the first broken spring, when the model knows it.
  virtual std::optional<double> first_fracture_time_s() const { return std::nullopt; }
  // Breaks by mode, when the model knows them.
  virtual std::optional<FractureRecord> fracture_record() const { return std::nullopt; }
};

enum class ForwardStatus { ok, failed };

struct ForwardResult {
  ForwardStatus status = ForwardStatus::failed;
  std::string message;  // why a run failed
  std::shared_ptr<const SimulatedShot> shot;
  bool ok() const { return status == ForwardStatus::ok && shot != nullptr; }
};

class ForwardModel {
 public:
  virtual ~ForwardModel() = default;
  // Must be safe to call concurrently from several threads (each call an independent run).
  // `parameters` holds every simulation-role parameter of the calibration, free or fixed.
  virtual ForwardResult run(const ParameterValues& parameters) const = 0;
};

}  // namespace kolsky::calibrate
