#pragma once
// The CDEM model (PAPER.md, DESIGN.md): every triangle of the mesh is a linear elastic
// constant-strain block that owns its three nodes (lumped mass rho * A * t / 3 each). Blocks
// that share an edge are joined by two semi-springs on that edge, at fraction s
// (MeshSettings::semi_spring_fraction) from each vertex; each semi-spring has a normal and a
// shear stiffness (Eqs. 1-2) and joins the coincident points of the two blocks.
//
// Spring stiffness (docs/solver.md): per unit interface area
//   k_n = factor_n * P * M / h,   k_s = factor_s * P * G / h,
// with M the plane P-wave modulus (plane stress E / (1 - nu^2); plane strain
// E (1 - nu) / ((1 + nu)(1 - 2 nu))), G the shear modulus, h the smaller altitude of the two
// blocks onto the shared edge and P = ModelOptions::penalty. Each semi-spring carries half the
// edge: K = k * t * L / 2. An intact mesh is then softer than the continuum by the relative
// compliance 2 / (factor * P) in uniaxial stress (docs/solver.md derives it).
//
// Storage is structure-of-arrays. Node n of block b has index 3 b + n; local edge j of a block
// runs from its node j to node (j + 1) % 3, counter-clockwise.
#include <cstdint>
#include <string>
#include <vector>

#include "kolsky/data/material.h"
#include "kolsky/data/settings.h"
#include "kolsky/solver/mesh.h"

namespace kolsky::solver {

struct ModelOptions {
  // Penalty P of the continuum-matched spring stiffness (see above): the default leaves the
  // intact mesh 2 % more compliant than the continuum in uniaxial stress (about 1 % on the
  // wave speed).
  double penalty = 100.0;
  // Platen contact stiffness per end vertex: factor * P * M * t * (half the end edges at the
  // vertex) / h, h the altitude of the block owning the node.
  double contact_stiffness_factor = 1.0;

  bool validate(std::string* error) const;
};

struct Model {
  int num_blocks = 0;
  int num_edges = 0;  // shared (interior) edges; two semi-springs each
  double thickness_m = 0.0;
  double density_kg_m3 = 0.0;
  double youngs_modulus_Pa = 0.0;
  double poisson_ratio = 0.0;
  data::PlaneModel plane = data::PlaneModel::plane_stress;
  double d11 = 0.0, d12 = 0.0, d33 = 0.0;  // plane elasticity matrix (Pa)
  double p_wave_modulus_Pa = 0.0;          // M
  double shear_modulus_Pa = 0.0;           // G
  double semi_spring_fraction = 0.05;
  double spring_penalty = 100.0;  // ModelOptions::penalty it was built with

  // Per node (3 * num_blocks).
  std::vector<double> x0, y0;  // reference position (m)
  std::vector<int> vertex;     // mesh vertex the node sits on
  std::vector<double> grad_x;  // dN_n/dx of the block's linear shape function (1/m)
  std::vector<double> grad_y;  // dN_n/dy
  // Per block.
  std::vector<double> volume;        // area * thickness (m^3)
  std::vector<double> node_mass;     // mass of each of its three nodes (kg)
  std::vector<double> min_altitude;  // smallest altitude (m)

  // Per block edge (3 * num_blocks, index 3 b + j).
  std::vector<int> neighbour_block;         // -1 on the boundary
  std::vector<std::int8_t> neighbour_edge;  // local edge index in the neighbour
  std::vector<int> edge_id;                 // shared edge index, -1 on the boundary
  // Semi-spring index (2 e or 2 e + 1) near this edge's start node; the other is its ^ 1.
  std::vector<int> start_spring;
  // The neighbour's nodes coincident with this edge's start and end node (own nodes on the
  // boundary, where the spring tensor is zero).
  std::vector<int> partner_start, partner_end;
  // Spring tensor S = K_n n n^T + K_s t t^T of one semi-spring of this edge (N/m), n the
  // outward normal of this block's edge.
  std::vector<double> spring_sxx, spring_syy, spring_sxy;

  // Single-precision copies of grad_x, grad_y and the spring tensors, read by the force kernel
  // (halves its coefficient traffic; the assembled operator stays exactly symmetric because
  // both sides of every spring and both uses of a gradient read the same rounded value).
  std::vector<float> kernel_grad_x, kernel_grad_y;
  std::vector<float> kernel_sxx, kernel_syy, kernel_sxy;

  // Per shared edge: block a owns the edge with local index edge_local_a, likewise b. The
  // semi-spring 2 e + 0 sits near node edge_local_a of block a, 2 e + 1 near the other end.
  std::vector<int> edge_block_a, edge_block_b;
  std::vector<std::int8_t> edge_local_a, edge_local_b;
  std::vector<double> edge_length;           // m
  std::vector<double> edge_nx, edge_ny;      // unit normal out of block a
  std::vector<double> spring_kn, spring_ks;  // per semi-spring of the edge (N/m)

  // Platen contact candidates: node indices and their penalty stiffness (N/m).
  std::vector<int> incident_contact_nodes, transmitted_contact_nodes;
  std::vector<double> incident_contact_k, transmitted_contact_k;

  int num_nodes() const { return 3 * num_blocks; }
  int num_springs() const { return 2 * num_edges; }
  double min_x() const;
  double max_x() const;
};

// Builds the model of `mesh`. Throws data::InputError for unusable material or settings.
Model build_model(const Mesh& mesh, const data::Material& material,
                  const data::MeshSettings& settings, double thickness_m,
                  const ModelOptions& options = {});

// Internal forces f = -K u of blocks and intact springs (no contact), for the displacement
// (ux, uy) of every node. `spring_intact` holds one flag per semi-spring (nullptr: all
// intact). Arrays have num_nodes() entries.
void internal_forces(const Model& model, const std::uint8_t* spring_intact, const double* ux,
                     const double* uy, double* fx, double* fy, int num_threads = 1);

// Block stresses (Pa) for displacement u: one value per block, in the global axes. With
// `corotational` the co-rotational blocks' R S R^T (docs/solver.md "Co-rotation").
void block_stresses(const Model& model, const double* ux, const double* uy, double* sxx,
                    double* syy, double* sxy, bool corotational = false);

// Strain energy of the blocks (J) for displacement u; with `corotational` of the Biot strain.
double block_strain_energy(const Model& model, const double* ux, const double* uy,
                           bool corotational = false);
double spring_energy(const Model& model, const std::uint8_t* spring_intact, const double* ux,
                     const double* uy);
// Spring energy with a weight (1 - damage) per semi-spring.
double spring_energy(const Model& model, const float* spring_weight, const double* ux,
                     const double* uy);

}  // namespace kolsky::solver
