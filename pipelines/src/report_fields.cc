// Report section: displacement fields, DIC (/dic) against the simulation (/simulation/frames)
// on the DIC's own points at the same frames, with their difference (the study's Table 2);
// and the simulated field over the camera's view when no DIC is stored.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "block_locator.h"
#include "dic_reader.h"
#include "report_builder.h"

namespace kolsky::pipelines::detail {
namespace {

struct SimulatedFrames {
  data::RowMatrixXd nodes;
  std::vector<double> times;
  std::unique_ptr<BlockLocator> locator;
};

std::string frame_group(int k) {
  char name[40];
  std::snprintf(name, sizeof name, "/simulation/frames/%04d", k);
  return name;
}

// Simulated displacement (m) at reference point (x, y) of simulation frame k, NaN outside.
std::pair<double, double> simulated_at(const SimulatedFrames& sim, const data::RowMatrixXd& u,
                                       double x, double y) {
  std::array<double, 3> w{};
  const int t = sim.locator->find(x, y, &w);
  if (t < 0) return {NAN, NAN};
  double ux = 0, uy = 0;
  for (int k = 0; k < 3; ++k) {
    const auto n = sim.locator->triangles()(t, k);
    ux += w[k] * u(n, 0);
    uy += w[k] * u(n, 1);
  }
  return {ux, uy};
}

int nearest_frame(const std::vector<double>& times, double t) {
  int best = -1;
  double gap = 1e300;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (std::abs(times[k] - t) < gap) {
      gap = std::abs(times[k] - t);
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace

void report_fields(const data::CaseReader& reader, const std::vector<int>& wanted,
                   ReportBuilder& out) {
  out.section("fields", "Displacement fields: DIC against simulation");
  const bool have_sim =
      reader.exists("/simulation/frames/time") && reader.exists("/simulation/mesh/nodes");
  const bool have_setup = reader.exists("/setup/scenario_toml");
  const auto dic = read_dic(reader);
  if (!dic) out.missing("/dic: DIC displacement fields (kolsky dic)");
  if (!have_sim) out.missing("/simulation/frames: simulated displacement frames (kolsky simulate)");
  if (!have_setup) out.missing("/setup: the camera placement needed to compare fields");
  if ((!dic && !have_sim) || !have_setup) {
    out.paragraph("No displacement fields to show.");
    return;
  }
  const data::Scenario s = data::read_setup(reader);
  const auto& cam = s.camera;
  SimulatedFrames sim;
  if (have_sim) {
    sim.nodes = reader.read_matrix("/simulation/mesh/nodes");
    sim.times = reader.read_vector("/simulation/frames/time");
    sim.locator = std::make_unique<BlockLocator>(
        sim.nodes, reader.read_int_matrix("/simulation/mesh/triangles"));
  }
  // Frames to show: given camera frame numbers, else three spread over what is stored.
  std::vector<int> frames = wanted;
  if (frames.empty()) {
    const int n = dic ? static_cast<int>(dic->frames.size()) : static_cast<int>(sim.times.size());
    for (int q : {1, 2, 3}) frames.push_back(std::max(0, q * (n - 1) / 3));
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    if (dic) {
      for (auto& f : frames) {
        f = static_cast<int>(
            std::lround((dic->frames[static_cast<std::size_t>(f)].time_s - cam.first_frame_time_s) *
                        cam.frame_rate_Hz));
      }
    } else {
      for (auto& f : frames)
        f = static_cast<int>(std::lround(
            (sim.times[static_cast<std::size_t>(f)] - cam.first_frame_time_s) * cam.frame_rate_Hz));
    }
  }
  out.paragraph("Horizontal displacement u (along the loading axis, px of the camera, " +
                format_number(cam.pixel_size_m * 1e3) + " mm/px). Transparent: no valid point.");
  for (int f : frames) {
    const double t = cam.frame_time_s(f);
    const int k = have_sim ? nearest_frame(sim.times, t) : -1;
    const data::RowMatrixXd u =
        k >= 0 ? reader.read_matrix(frame_group(k) + "/displacement") : data::RowMatrixXd();
    const DicFrame* d = nullptr;
    if (dic) {
      for (const auto& fr : dic->frames) {
        if (std::abs(fr.time_s - t) < 0.25 / cam.frame_rate_Hz) d = &fr;
      }
    }
    out.raw("<h3>Frame " + std::to_string(f) + ", t = " + format_number(t * 1e6) + " us</h3>\n");
    if (d != nullptr) {
      // On the DIC grid.
      FieldImage measured, simulated, difference;
      for (FieldImage* fi : {&measured, &simulated, &difference}) {
        fi->rows = dic->rows;
        fi->cols = dic->cols;
        fi->values.assign(static_cast<std::size_t>(dic->rows) * dic->cols, NAN);
      }
      double sum2 = 0.0;
      int count = 0;
      for (std::size_t p = 0; p < d->u_px.size(); ++p) {
        const std::size_t cell = static_cast<std::size_t>(dic->row[p]) * dic->cols + dic->col[p];
        if (!d->valid[p]) continue;
        measured.values[cell] = d->u_px[p];
        if (k < 0) continue;
        const double x = (dic->x_px[p] - cam.specimen_centre_px.x) * cam.pixel_size_m;
        const double y = (cam.specimen_centre_px.y - dic->y_px[p]) * cam.pixel_size_m;
        const auto [ux, uy] = simulated_at(sim, u, x, y);
        (void)uy;
        if (!std::isfinite(ux)) continue;
        simulated.values[cell] = ux / cam.pixel_size_m;
        difference.values[cell] = d->u_px[p] - simulated.values[cell];
        sum2 += difference.values[cell] * difference.values[cell];
        ++count;
      }
      double lo = 0, hi = 0;
      field_limits(measured, &lo, &hi);
      simulated.lo = measured.lo = lo;
      simulated.hi = measured.hi = hi;
      difference.diverging = true;
      const int scale = std::max(1, 320 / std::max(1, dic->cols));
      out.begin_row();
      out.field("dic_u_" + std::to_string(f), measured, scale, "u (px)",
                "DIC, frame " + std::to_string(f));
      if (k >= 0) {
        out.field("sim_u_" + std::to_string(f), simulated, scale, "u (px)",
                  "simulation, same points");
        out.field("diff_u_" + std::to_string(f), difference, scale, "du (px)",
                  "DIC minus simulation");
      }
      out.end_row();
      if (count > 0) {
        out.paragraph("RMS difference over " + std::to_string(count) +
                      " valid points: " + format_number(std::sqrt(sum2 / count)) + " px.");
      }
    } else if (k >= 0) {
      const int step = 6;
      FieldImage simulated;
      simulated.rows = cam.height_px / step;
      simulated.cols = cam.width_px / step;
      simulated.values.assign(static_cast<std::size_t>(simulated.rows) * simulated.cols, NAN);
      for (int r = 0; r < simulated.rows; ++r) {
        for (int c = 0; c < simulated.cols; ++c) {
          const double x = (c * step - cam.specimen_centre_px.x) * cam.pixel_size_m;
          const double y = (cam.specimen_centre_px.y - r * step) * cam.pixel_size_m;
          const auto [ux, uy] = simulated_at(sim, u, x, y);
          (void)uy;
          simulated.values[static_cast<std::size_t>(r) * simulated.cols + c] =
              ux / cam.pixel_size_m;
        }
      }
      out.field("sim_u_" + std::to_string(f), simulated, 2, "u (px)",
                "simulation over the camera's view (no DIC for this frame)");
    }
  }
}

}  // namespace kolsky::pipelines::detail
