#include "kolsky/calibrate/cdem_forward_model.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <variant>

#include "kolsky/data/error.h"
#include "kolsky/run/scenario_run.h"
#include "kolsky/solver/simulate.h"

namespace kolsky::calibrate {
namespace {

// Finds the block whose reference triangle holds a point: a uniform grid of block bounding
// boxes; outside every block, the block with the nearest centroid.
class BlockLocator {
 public:
  explicit BlockLocator(const solver::Model& m) : x0_(m.x0), y0_(m.y0), nb_(m.num_blocks) {
    xmin_ = *std::min_element(x0_.begin(), x0_.end());
    ymin_ = *std::min_element(y0_.begin(), y0_.end());
    const double xmax = *std::max_element(x0_.begin(), x0_.end());
    const double ymax = *std::max_element(y0_.begin(), y0_.end());
    const double side = std::sqrt((xmax - xmin_) * (ymax - ymin_) / std::max(1, nb_)) * 2.0;
    cell_ = std::max(side, 1e-12);
    nx_ = std::max(1, static_cast<int>(std::ceil((xmax - xmin_) / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil((ymax - ymin_) / cell_)));
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    for (int b = 0; b < nb_; ++b) {
      double bx0 = INFINITY, bx1 = -INFINITY, by0 = INFINITY, by1 = -INFINITY;
      for (int n = 0; n < 3; ++n) {
        bx0 = std::min(bx0, x0_[3 * b + n]);
        bx1 = std::max(bx1, x0_[3 * b + n]);
        by0 = std::min(by0, y0_[3 * b + n]);
        by1 = std::max(by1, y0_[3 * b + n]);
      }
      for (int i = cx(bx0); i <= cx(bx1); ++i) {
        for (int j = cy(by0); j <= cy(by1); ++j) cells_[i * ny_ + j].push_back(b);
      }
    }
  }
  // Block and barycentric weights of (x, y) (extrapolated when outside every block).
  int locate(double x, double y, double w[3]) const {
    const double tol = -1e-9;
    if (x >= xmin_ && y >= ymin_ && cx(x) < nx_ && cy(y) < ny_) {
      for (int b : cells_[cx(x) * ny_ + cy(y)]) {
        weights(b, x, y, w);
        if (w[0] >= tol && w[1] >= tol && w[2] >= tol) return b;
      }
    }
    int best = 0;
    double best_d = INFINITY;
    for (int b = 0; b < nb_; ++b) {
      const double gx = (x0_[3 * b] + x0_[3 * b + 1] + x0_[3 * b + 2]) / 3.0 - x;
      const double gy = (y0_[3 * b] + y0_[3 * b + 1] + y0_[3 * b + 2]) / 3.0 - y;
      if (gx * gx + gy * gy < best_d) {
        best_d = gx * gx + gy * gy;
        best = b;
      }
    }
    weights(best, x, y, w);
    return best;
  }

 private:
  int cx(double x) const { return std::clamp(static_cast<int>((x - xmin_) / cell_), 0, nx_ - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>((y - ymin_) / cell_), 0, ny_ - 1); }
  void weights(int b, double x, double y, double w[3]) const {
    const double x1 = x0_[3 * b], y1 = y0_[3 * b];
    const double x2 = x0_[3 * b + 1], y2 = y0_[3 * b + 1];
    const double x3 = x0_[3 * b + 2], y3 = y0_[3 * b + 2];
    const double det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
    w[0] = ((y2 - y3) * (x - x3) + (x3 - x2) * (y - y3)) / det;
    w[1] = ((y3 - y1) * (x - x3) + (x1 - x3) * (y - y3)) / det;
    w[2] = 1.0 - w[0] - w[1];
  }
  std::vector<double> x0_, y0_;
  int nb_;
  double xmin_ = 0.0, ymin_ = 0.0, cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
};

class CdemShot : public SimulatedShot {
 public:
  CdemShot(const solver::Model& model, const data::Scenario& s, solver::SimulationResult&& r)
      : locator_(model), waves_(std::move(r.face_waves)), pulse_(s.loading) {
    if (!r.cracks.empty()) first_fracture_s_ = r.cracks.front().time_s;
    if (const auto* emc = std::get_if<data::ExtendedMohrCoulombStrength>(&s.material.strength)) {
      record_.envelope_pressure_scale_Pa =
          data::hel_pressure_Pa(emc->hel_Pa, s.material.poisson_ratio);
      record_.envelope_stress_scale_Pa =
          data::hel_shear_stress_Pa(emc->hel_Pa, s.material.poisson_ratio);
    }
    for (const auto& c : r.cracks) {
      if (c.mode == solver::FractureMode::tension) {
        if (!record_.first_tension_s) record_.first_tension_s = c.time_s;
        ++record_.tension;
      } else if (c.mode == solver::FractureMode::shear) {
        if (!record_.first_shear_s) record_.first_shear_s = c.time_s;
        ++record_.shear;
        record_.shear_pressures_Pa.push_back(c.pressure_Pa);
      }
    }
    for (auto& f : r.frames) {
      times_.push_back(f.time_s);
      ux_.push_back(std::move(f.ux));
      uy_.push_back(std::move(f.uy));
    }
    e_i_ = s.bars.incident.youngs_modulus_Pa;
    ea_i_ = s.bars.incident.youngs_modulus_Pa * s.bars.incident.area_m2();
    ea_t_ = s.bars.transmitted.youngs_modulus_Pa * s.bars.transmitted.area_m2();
    area_s_ = s.specimen.cross_section_m2();
  }
  double gauge(GaugeChannel c, double t) const override {
    switch (c) {
      case GaugeChannel::incident:
        return incident(t);
      case GaugeChannel::reflected:
        return wave(waves_.reflected, t);
      case GaugeChannel::transmitted:
        return wave(waves_.transmitted, t);
      case GaugeChannel::stress:
        return (ea_i_ * (incident(t) + wave(waves_.reflected, t)) +
                ea_t_ * wave(waves_.transmitted, t)) /
               (2.0 * area_s_);
    }
    return 0.0;
  }
  std::optional<double> first_fracture_time_s() const override { return first_fracture_s_; }
  std::optional<FractureRecord> fracture_record() const override { return record_; }
  void displacement(double x, double y, double t, double* ux, double* uy) const override {
    *ux = 0.0;
    *uy = 0.0;
    if (times_.empty()) return;
    double w[3];
    const int b = locator_.locate(x, y, w);
    // Frames bracketing t, linear in time; held outside the stored span.
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    const std::size_t k1 = std::min<std::size_t>(it - times_.begin(), times_.size() - 1);
    const std::size_t k0 = k1 == 0 ? 0 : k1 - 1;
    const double span = times_[k1] - times_[k0];
    const double a = span > 0.0 ? std::clamp((t - times_[k0]) / span, 0.0, 1.0) : 0.0;
    for (int n = 0; n < 3; ++n) {
      const std::size_t i = 3 * static_cast<std::size_t>(b) + n;
      *ux += w[n] * ((1.0 - a) * ux_[k0][i] + a * ux_[k1][i]);
      *uy += w[n] * ((1.0 - a) * uy_[k0][i] + a * uy_[k1][i]);
    }
  }

 private:
  // The incident wave the solver applied (its strain = pulse stress / E_b), at any time: the
  // stored face wave covers only the simulated span, and the gauge superposition
  // (GaugeSeries::incident_overlap_s) asks for it a round trip later.
  double incident(double t) const { return pulse_.stress_Pa(t) / e_i_; }
  double wave(const std::vector<double>& v, double t) const {
    if (v.empty() || !(waves_.dt_s > 0.0)) return 0.0;
    const double s = (t - waves_.start_s) / waves_.dt_s;
    if (s <= 0.0) return s < 0.0 ? 0.0 : v.front();
    const auto k = static_cast<std::size_t>(s);
    if (k + 1 >= v.size()) return v.back();
    const double a = s - static_cast<double>(k);
    return (1.0 - a) * v[k] + a * v[k + 1];
  }
  BlockLocator locator_;
  bar::FaceWaves waves_;
  data::IncidentPulse pulse_;
  std::optional<double> first_fracture_s_;
  FractureRecord record_;
  std::vector<double> times_;
  std::vector<std::vector<double>> ux_, uy_;
  double e_i_ = 1.0, ea_i_ = 0.0, ea_t_ = 0.0, area_s_ = 1.0;
};

}  // namespace

bool CdemOptions::validate(std::string* error) const {
  if (!(end_time_s >= 0.0) || !(frame_interval_s >= 0.0) || !(time_step_s >= 0.0)) {
    *error = "CdemOptions: end_time_s, frame_interval_s and time_step_s must not be negative";
    return false;
  }
  if (!(time_step_safety > 0.0 && time_step_safety <= 1.0)) {
    *error = "CdemOptions::time_step_safety must lie in (0, 1]";
    return false;
  }
  if (threads_per_run < 1) {
    *error = "CdemOptions::threads_per_run must be at least 1";
    return false;
  }
  return model.validate(error);
}

CdemForwardModel::CdemForwardModel(data::Scenario scenario, CdemOptions options)
    : CdemForwardModel(scenario, run::mesh_scenario(scenario), options) {}

CdemForwardModel::CdemForwardModel(data::Scenario scenario, solver::Mesh mesh, CdemOptions options)
    : scenario_(std::move(scenario)),
      mesh_(std::make_shared<const solver::Mesh>(std::move(mesh))),
      options_(options) {
  std::string error;
  if (!options_.validate(&error)) throw data::InputError(error);
  if (options_.end_time_s <= 0.0) options_.end_time_s = scenario_.output.end_time_s;
  if (!(options_.end_time_s > 0.0)) {
    throw data::InputError("CdemForwardModel: no end time (scenario output.end_time_us)");
  }
  if (options_.frame_interval_s <= 0.0) {
    options_.frame_interval_s = 0.5 / scenario_.camera.frame_rate_Hz;
  }
}

double CdemForwardModel::stable_time_step_s(const ParameterValues& parameters) const {
  const data::Scenario s = apply_parameters(scenario_, parameters);
  return solver::stable_time_step(run::scenario_model(s, *mesh_, options_.model)).limit_s;
}

ForwardResult CdemForwardModel::run(const ParameterValues& parameters) const {
  try {
    const data::Scenario s = apply_parameters(scenario_, parameters);
    const solver::Model m = run::scenario_model(s, *mesh_, options_.model);
    run::RunOptions ro;
    ro.end_time_s = options_.end_time_s;
    ro.time_step_s = options_.time_step_s;
    ro.time_step_safety = options_.time_step_safety;
    ro.num_threads = options_.threads_per_run;
    ro.fracture = options_.fracture;  // breaking by the run's strengths
    ro.face_contact = false;          // broken pairs only
    const int frames =
        static_cast<int>(std::floor(options_.end_time_s / options_.frame_interval_s));
    ro.output_times_s.emplace();
    for (int k = 0; k <= frames; ++k) ro.output_times_s->push_back(k * options_.frame_interval_s);
    solver::SimulationResult r = run::simulate_scenario(s, m, ro);
    if (!r.ok()) return {ForwardStatus::failed, "CDEM run: " + r.message, nullptr};
    return {ForwardStatus::ok, "", std::make_shared<CdemShot>(m, s, std::move(r))};
  } catch (const std::exception& e) {
    return {ForwardStatus::failed, std::string("CDEM run: ") + e.what(), nullptr};
  }
}

}  // namespace kolsky::calibrate
