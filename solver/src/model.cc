#include "kolsky/solver/model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "cst.h"
#include "edge_copies.h"
#include "kernel.h"
#include "kolsky/data/error.h"

namespace kolsky::solver {

bool ModelOptions::validate(std::string* error) const {
  if (!(penalty > 0.0)) {
    *error = "ModelOptions::penalty must be positive";
    return false;
  }
  if (!(contact_stiffness_factor > 0.0)) {
    *error = "ModelOptions::contact_stiffness_factor must be positive";
    return false;
  }
  return true;
}

double Model::min_x() const { return x0.empty() ? 0.0 : *std::min_element(x0.begin(), x0.end()); }
double Model::max_x() const { return x0.empty() ? 0.0 : *std::max_element(x0.begin(), x0.end()); }

Model build_model(const Mesh& mesh, const data::Material& material,
                  const data::MeshSettings& settings, double thickness_m,
                  const ModelOptions& options) {
  std::string error;
  if (!options.validate(&error)) throw data::InputError(error);
  const double E = material.youngs_modulus_Pa, nu = material.poisson_ratio;
  if (!(E > 0.0)) throw data::InputError("material.youngs_modulus must be positive");
  if (!(material.density_kg_m3 > 0.0)) throw data::InputError("material.density must be positive");
  if (!(nu > -1.0 && nu < 0.5))
    throw data::InputError("material.poisson_ratio must lie in (-1, 0.5)");
  if (!(thickness_m > 0.0)) throw data::InputError("specimen.thickness must be positive");
  const double s = settings.semi_spring_fraction;
  if (!(s >= 0.0 && s < 0.5))
    throw data::InputError("mesh.semi_spring_fraction must lie in [0, 0.5)");
  if (!(settings.spring_normal_stiffness_factor > 0.0) ||
      !(settings.spring_shear_stiffness_factor > 0.0)) {
    throw data::InputError("mesh spring stiffness factors must be positive");
  }
  if (mesh.triangles.empty()) throw data::InputError("the mesh has no triangles");

  Model m;
  const int nb = static_cast<int>(mesh.triangles.size());
  m.num_blocks = nb;
  m.thickness_m = thickness_m;
  m.density_kg_m3 = material.density_kg_m3;
  m.youngs_modulus_Pa = E;
  m.poisson_ratio = nu;
  m.plane = settings.plane;
  m.semi_spring_fraction = s;
  m.spring_penalty = options.penalty;
  m.shear_modulus_Pa = E / (2.0 * (1.0 + nu));
  if (settings.plane == data::PlaneModel::plane_stress) {
    m.d11 = E / (1.0 - nu * nu);
    m.d12 = nu * m.d11;
  } else {
    const double f = E / ((1.0 + nu) * (1.0 - 2.0 * nu));
    m.d11 = f * (1.0 - nu);
    m.d12 = f * nu;
  }
  m.d33 = m.shear_modulus_Pa;
  m.p_wave_modulus_Pa = m.d11;

  const int nn = 3 * nb;
  m.x0.resize(nn);
  m.y0.resize(nn);
  m.vertex.resize(nn);
  m.grad_x.resize(nn);
  m.grad_y.resize(nn);
  m.volume.resize(nb);
  m.node_mass.resize(nb);
  m.min_altitude.resize(nb);
  m.neighbour_block.assign(nn, -1);
  m.neighbour_edge.assign(nn, 0);
  m.edge_id.assign(nn, -1);
  m.start_spring.assign(nn, -1);
  m.partner_start.resize(nn);
  m.partner_end.resize(nn);
  for (int be = 0; be < nn; ++be) {
    m.partner_start[be] = be;
    m.partner_end[be] = 3 * (be / 3) + (be % 3 + 1) % 3;
  }
  m.spring_sxx.assign(nn, 0.0);
  m.spring_syy.assign(nn, 0.0);
  m.spring_sxy.assign(nn, 0.0);

  std::vector<double> altitude(nn);  // altitude onto edge j of block b, index 3 b + j
  std::vector<double> length(nn);
  for (int b = 0; b < nb; ++b) {
    const auto& t = mesh.triangles[b];
    double px[3], py[3];
    for (int i = 0; i < 3; ++i) {
      px[i] = mesh.vertices[t[i]].x;
      py[i] = mesh.vertices[t[i]].y;
      m.x0[3 * b + i] = px[i];
      m.y0[3 * b + i] = py[i];
      m.vertex[3 * b + i] = t[i];
    }
    const double two_a = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    if (!(two_a > 0.0)) throw data::InputError("the mesh has a degenerate or inverted triangle");
    double min_alt = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      m.grad_x[3 * b + i] = (py[i1] - py[i2]) / two_a;
      m.grad_y[3 * b + i] = (px[i2] - px[i1]) / two_a;
      const double len = std::hypot(px[i1] - px[i], py[i1] - py[i]);
      length[3 * b + i] = len;
      altitude[3 * b + i] = two_a / len;
      min_alt = std::min(min_alt, two_a / len);
    }
    m.volume[b] = 0.5 * two_a * thickness_m;
    m.node_mass[b] = material.density_kg_m3 * m.volume[b] / 3.0;
    m.min_altitude[b] = min_alt;
  }

  // Shared edges, in order of first appearance.
  std::map<std::pair<int, int>, int> open_edges;  // vertex pair -> block edge 3 b + j
  for (int b = 0; b < nb; ++b) {
    const auto& t = mesh.triangles[b];
    for (int j = 0; j < 3; ++j) {
      const int va = t[j], vb = t[(j + 1) % 3];
      const std::pair<int, int> key{std::min(va, vb), std::max(va, vb)};
      auto it = open_edges.find(key);
      if (it == open_edges.end()) {
        open_edges.emplace(key, 3 * b + j);
        continue;
      }
      const int ea = it->second, eb = 3 * b + j;
      open_edges.erase(it);
      const int e = m.num_edges++;
      const int ba = ea / 3, ja = ea % 3;
      m.edge_block_a.push_back(ba);
      m.edge_local_a.push_back(static_cast<std::int8_t>(ja));
      m.edge_block_b.push_back(b);
      m.edge_local_b.push_back(static_cast<std::int8_t>(j));
      const double len = length[ea];
      const int a0 = 3 * ba + ja, a1 = 3 * ba + (ja + 1) % 3;
      const double nx = (m.y0[a1] - m.y0[a0]) / len, ny = -(m.x0[a1] - m.x0[a0]) / len;
      const double h = std::min(altitude[ea], altitude[eb]);
      const double kn = settings.spring_normal_stiffness_factor * options.penalty *
                        m.p_wave_modulus_Pa / h * thickness_m * 0.5 * len;
      const double ks = settings.spring_shear_stiffness_factor * options.penalty *
                        m.shear_modulus_Pa / h * thickness_m * 0.5 * len;
      m.edge_length.push_back(len);
      m.edge_nx.push_back(nx);
      m.edge_ny.push_back(ny);
      m.spring_kn.push_back(kn);
      m.spring_ks.push_back(ks);
      const double sxx = kn * nx * nx + ks * ny * ny;
      const double syy = kn * ny * ny + ks * nx * nx;
      const double sxy = (kn - ks) * nx * ny;
      for (const int be : {ea, eb}) {
        m.spring_sxx[be] = sxx;
        m.spring_syy[be] = syy;
        m.spring_sxy[be] = sxy;
        m.edge_id[be] = e;
      }
      m.neighbour_block[ea] = b;
      m.neighbour_edge[ea] = static_cast<std::int8_t>(j);
      m.neighbour_block[eb] = ba;
      m.neighbour_edge[eb] = static_cast<std::int8_t>(ja);
      m.start_spring[ea] = 2 * e;
      m.start_spring[eb] = 2 * e + 1;
      // Block b's edge j runs opposite to block a's edge ja.
      m.partner_start[ea] = 3 * b + (j + 1) % 3;
      m.partner_end[ea] = 3 * b + j;
      m.partner_start[eb] = 3 * ba + (ja + 1) % 3;
      m.partner_end[eb] = 3 * ba + ja;
    }
  }

  // Platen contact candidates: nodes of blocks owning an end edge, at the end edge's vertices.
  auto add_contacts = [&](BoundaryTag tag, std::vector<int>& nodes, std::vector<double>& ks) {
    std::map<int, double> tributary;  // node -> half the end-edge length at it
    for (const auto& [key, be] : open_edges) {
      (void)key;
      const int b = be / 3, j = be % 3;
      const int va = m.vertex[3 * b + j], vb = m.vertex[3 * b + (j + 1) % 3];
      bool is_end = false;
      for (const auto& edge : mesh.boundary_edges) {
        if (edge.tag == tag && ((edge.a == va && edge.b == vb) || (edge.a == vb && edge.b == va))) {
          is_end = true;
          break;
        }
      }
      if (!is_end) continue;
      tributary[3 * b + j] += 0.5 * length[be];
      tributary[3 * b + (j + 1) % 3] += 0.5 * length[be];
    }
    for (const auto& [node, trib] : tributary) {
      nodes.push_back(node);
      ks.push_back(options.contact_stiffness_factor * options.penalty * m.p_wave_modulus_Pa *
                   thickness_m * trib / m.min_altitude[node / 3]);
    }
  };
  m.kernel_grad_x.assign(m.grad_x.begin(), m.grad_x.end());
  m.kernel_grad_y.assign(m.grad_y.begin(), m.grad_y.end());
  m.kernel_sxx.assign(m.spring_sxx.begin(), m.spring_sxx.end());
  m.kernel_syy.assign(m.spring_syy.begin(), m.spring_syy.end());
  m.kernel_sxy.assign(m.spring_sxy.begin(), m.spring_sxy.end());
  add_contacts(BoundaryTag::incident_end, m.incident_contact_nodes, m.incident_contact_k);
  add_contacts(BoundaryTag::transmitted_end, m.transmitted_contact_nodes, m.transmitted_contact_k);
  return m;
}

void internal_forces(const Model& model, const std::uint8_t* spring_intact, const double* ux,
                     const double* uy, double* fx, double* fy, int num_threads) {
  const detail::KernelView k(model);
  const int nb = model.num_blocks;
  if (spring_intact == nullptr) {
#pragma omp parallel for num_threads(num_threads) schedule(static)
    for (int b = 0; b < nb; ++b) {
      detail::block_forces<true, std::uint8_t>(k, nullptr, ux, uy, b, fx + 3 * b, fy + 3 * b);
    }
  } else {
#pragma omp parallel for num_threads(num_threads) schedule(static)
    for (int b = 0; b < nb; ++b) {
      detail::block_forces<false>(k, spring_intact, ux, uy, b, fx + 3 * b, fy + 3 * b);
    }
  }
}

namespace {
// Displacement gradient h_ij = d u_i / d X_j of block b.
struct Gradient {
  double h11 = 0.0, h12 = 0.0, h21 = 0.0, h22 = 0.0;
};
Gradient block_gradient(const Model& model, const double* ux, const double* uy, int b) {
  Gradient g;
  for (int i = 0; i < 3; ++i) {
    const int n = 3 * b + i;
    g.h11 += model.grad_x[n] * ux[n];
    g.h12 += model.grad_y[n] * ux[n];
    g.h21 += model.grad_x[n] * uy[n];
    g.h22 += model.grad_y[n] * uy[n];
  }
  return g;
}
detail::CorotatedStress corotated(const Model& model, const Gradient& g) {
  return detail::corotated_stress(model.d11, model.d12, model.d33, g.h11, g.h12, g.h21, g.h22);
}
}  // namespace

void block_stresses(const Model& model, const double* ux, const double* uy, double* sxx,
                    double* syy, double* sxy, bool corotational) {
  for (int b = 0; b < model.num_blocks; ++b) {
    if (corotational) {
      detail::global_stress(corotated(model, block_gradient(model, ux, uy, b)), &sxx[b], &syy[b],
                            &sxy[b]);
      continue;
    }
    const auto [exx, eyy, gxy] = detail::cst_strain(model, ux, uy, b);
    sxx[b] = model.d11 * exx + model.d12 * eyy;
    syy[b] = model.d12 * exx + model.d11 * eyy;
    sxy[b] = model.d33 * gxy;
  }
}

double block_strain_energy(const Model& model, const double* ux, const double* uy,
                           bool corotational) {
  double sum = 0.0;
  for (int b = 0; b < model.num_blocks; ++b) {
    if (corotational) {
      const detail::CorotatedStress r = corotated(model, block_gradient(model, ux, uy, b));
      sum += 0.5 * model.volume[b] * (r.s11 * r.e11 + r.s22 * r.e22 + r.s12 * r.g12);
      continue;
    }
    const auto [exx, eyy, gxy] = detail::cst_strain(model, ux, uy, b);
    const double sx = model.d11 * exx + model.d12 * eyy;
    const double sy = model.d12 * exx + model.d11 * eyy;
    const double sq = model.d33 * gxy;
    sum += 0.5 * model.volume[b] * (sx * exx + sy * eyy + sq * gxy);
  }
  return sum;
}

namespace {
template <typename Weight>
double weighted_spring_energy(const Model& model, const Weight* spring_intact, const double* ux,
                              const double* uy) {
  double sum = 0.0;
  for (int e = 0; e < model.num_edges; ++e) {
    const detail::SemiSpringGaps g = detail::semi_spring_gaps(model, ux, uy, e);
    const double d[2][2] = {{g.x[0], g.y[0]}, {g.x[1], g.y[1]}};
    const double nx = model.edge_nx[e], ny = model.edge_ny[e];
    for (int k = 0; k < 2; ++k) {
      const double w =
          spring_intact != nullptr ? static_cast<double>(spring_intact[2 * e + k]) : 1.0;
      if (w == 0.0) continue;
      const double dn = d[k][0] * nx + d[k][1] * ny;
      const double dt = -d[k][0] * ny + d[k][1] * nx;
      sum += w * 0.5 * (model.spring_kn[e] * dn * dn + model.spring_ks[e] * dt * dt);
    }
  }
  return sum;
}

}  // namespace

double spring_energy(const Model& model, const std::uint8_t* spring_intact, const double* ux,
                     const double* uy) {
  return weighted_spring_energy(model, spring_intact, ux, uy);
}

double spring_energy(const Model& model, const float* spring_weight, const double* ux,
                     const double* uy) {
  return weighted_spring_energy(model, spring_weight, ux, uy);
}

}  // namespace kolsky::solver
