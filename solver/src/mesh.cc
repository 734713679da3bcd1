#include "kolsky/solver/mesh.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "kolsky/data/error.h"
#include "kolsky/data/geometry.h"
#include "kolsky/data/units.h"

namespace kolsky::solver {
namespace {

// gmsh keeps one global model: serialise every use of it and always finalize.
std::mutex& gmsh_mutex() {
  static std::mutex mutex;
  return mutex;
}

class GmshSession {
 public:
  explicit GmshSession(bool verbose) {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", verbose ? 1 : 0);
    gmsh::option::setNumber("General.Verbosity", verbose ? 5 : 0);
    gmsh::model::add("kolsky_specimen");
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

using DimTags = std::vector<std::pair<int, int>>;

void place(const DimTags& entity, const data::Point2& centre, double angle_rad) {
  if (angle_rad != 0.0) gmsh::model::occ::rotate(entity, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, angle_rad);
  gmsh::model::occ::translate(entity, centre.x, centre.y, 0.0);
}

int add_slot(const data::SlotFlaw& slot) {
  namespace occ = gmsh::model::occ;
  const double r = 0.5 * slot.width_m;
  int tag = 0;
  if (slot.ends == data::SlotEnds::square) {
    tag = occ::addRectangle(-0.5 * slot.length_m, -r, 0.0, slot.length_m, slot.width_m);
  } else {
    const double a = 0.5 * slot.length_m - r;  // centres of the end arcs at x = +-a
    if (a <= 0.0) {
      tag = occ::addDisk(0.0, 0.0, 0.0, 0.5 * slot.length_m, 0.5 * slot.length_m);
    } else {
      // Semicircular ends as two quarter arcs each (a half arc does not define its plane).
      const int p1 = occ::addPoint(-a, -r, 0.0);
      const int p2 = occ::addPoint(a, -r, 0.0);
      const int tip2 = occ::addPoint(a + r, 0.0, 0.0);
      const int p3 = occ::addPoint(a, r, 0.0);
      const int p4 = occ::addPoint(-a, r, 0.0);
      const int tip1 = occ::addPoint(-a - r, 0.0, 0.0);
      const int c1 = occ::addPoint(a, 0.0, 0.0);
      const int c2 = occ::addPoint(-a, 0.0, 0.0);
      const int loop = occ::addCurveLoop(
          {occ::addLine(p1, p2), occ::addCircleArc(p2, c1, tip2), occ::addCircleArc(tip2, c1, p3),
           occ::addLine(p3, p4), occ::addCircleArc(p4, c2, tip1), occ::addCircleArc(tip1, c2, p1)});
      tag = occ::addPlaneSurface({loop});
    }
  }
  place({{2, tag}}, slot.centre_m, slot.angle_rad);
  return tag;
}

int add_ellipse(const data::EllipseFlaw& hole) {
  // OpenCASCADE needs rx >= ry: swap the axes and turn by 90 degrees when needed.
  double rx = 0.5 * hole.axis_1_m;
  double ry = 0.5 * hole.axis_2_m;
  double angle = hole.angle_rad;
  if (ry > rx) {
    std::swap(rx, ry);
    angle += 0.5 * data::units::pi;
  }
  const int tag = gmsh::model::occ::addDisk(0.0, 0.0, 0.0, rx, ry);
  place({{2, tag}}, hole.centre_m, angle);
  return tag;
}

double segment_distance(const data::Point2& p, const data::Point2& a, const data::Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double s = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return std::hypot(p.x - a.x - s * dx, p.y - a.y - s * dy);
}

// Distance from p to the outline boundary (not signed).
double outline_distance(const data::Outline& outline, const data::Point2& p) {
  if (outline.shape == data::OutlineShape::disc) {
    return std::abs(std::hypot(p.x, p.y) - 0.5 * outline.diameter_m);
  }
  const double hx = 0.5 * outline.length_m, hy = 0.5 * outline.height_m;
  const double dx = hx - std::abs(p.x), dy = hy - std::abs(p.y);
  if (dx >= 0.0 && dy >= 0.0) return std::min(dx, dy);
  return std::hypot(std::max(-dx, 0.0), std::max(-dy, 0.0));
}

void validate_settings(const data::Specimen& specimen, const data::MeshSettings& settings) {
  if (!(settings.max_element_size_m > 0.0)) {
    throw data::InputError("mesh.max_element_size must be positive");
  }
  if (settings.flaw_refinement_size_m > 0.0 && !(settings.flaw_refinement_distance_m > 0.0)) {
    throw data::InputError("mesh.flaw_refinement_distance must be positive when refining");
  }
  const auto& o = specimen.outline;
  const bool ok = o.shape == data::OutlineShape::disc ? o.diameter_m > 0.0
                                                      : (o.length_m > 0.0 && o.height_m > 0.0);
  if (!ok) throw data::InputError("specimen outline has no positive size");
}

}  // namespace

double Mesh::min_edge_length() const {
  double h = std::numeric_limits<double>::infinity();
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const auto& a = vertices[t[k]];
      const auto& b = vertices[t[(k + 1) % 3]];
      h = std::min(h, std::hypot(b.x - a.x, b.y - a.y));
    }
  }
  return h;
}

double Mesh::max_edge_length() const {
  double h = 0.0;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const auto& a = vertices[t[k]];
      const auto& b = vertices[t[(k + 1) % 3]];
      h = std::max(h, std::hypot(b.x - a.x, b.y - a.y));
    }
  }
  return h;
}

double Mesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles) {
    const auto& a = vertices[t[0]];
    const auto& b = vertices[t[1]];
    const auto& c = vertices[t[2]];
    sum += 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
  }
  return sum;
}

Mesh mesh_specimen(const data::Specimen& specimen, const data::MeshSettings& settings,
                   const MeshOptions& options) {
  validate_settings(specimen, settings);
  const double h_max = settings.max_element_size_m;
  const bool refine = settings.flaw_refinement_size_m > 0.0 && !specimen.flaws.empty();

  // Flaw polygons for the size field (distance to the nearest flaw boundary).
  std::vector<std::vector<data::Point2>> flaw_polygons;
  if (refine) {
    for (const auto& flaw : specimen.flaws) {
      flaw_polygons.push_back(data::flaw_polygon(flaw, 1e-3 * settings.flaw_refinement_size_m));
    }
  }

  std::vector<std::size_t> node_tags;
  std::vector<double> coords;
  std::vector<std::size_t> tri_nodes;
  {
    std::lock_guard<std::mutex> lock(gmsh_mutex());
    try {
      GmshSession session(options.verbose);
      namespace occ = gmsh::model::occ;
      gmsh::option::setNumber("General.NumThreads", 1);
      gmsh::option::setNumber("Mesh.MaxNumThreads1D", 1);
      gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
      gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay
      gmsh::option::setNumber("Mesh.RandomFactor", 1e-9);
      gmsh::option::setNumber("Mesh.ElementOrder", 1);
      gmsh::option::setNumber("Mesh.MeshSizeMax", h_max);
      gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
      gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
      gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
      gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
      // Curves are split by the size field alone: gmsh's floors of 7 points per circle and 3
      // per curve would cut each quarter arc of a 1 mm slot end in two (0.38 mm chords at 1 mm
      // elements), and the small blocks there set the stable step (docs/solver.md "Mesh").
      gmsh::option::setNumber("Mesh.MinimumCirclePoints", 0);
      gmsh::option::setNumber("Mesh.MinimumCurvePoints", 2);

      const auto& o = specimen.outline;
      const int body = o.shape == data::OutlineShape::disc
                           ? occ::addDisk(0.0, 0.0, 0.0, 0.5 * o.diameter_m, 0.5 * o.diameter_m)
                           : occ::addRectangle(-0.5 * o.length_m, -0.5 * o.height_m, 0.0,
                                               o.length_m, o.height_m);
      DimTags tools;
      for (const auto& flaw : specimen.flaws) {
        const int tag = std::holds_alternative<data::SlotFlaw>(flaw)
                            ? add_slot(std::get<data::SlotFlaw>(flaw))
                            : add_ellipse(std::get<data::EllipseFlaw>(flaw));
        tools.emplace_back(2, tag);
      }
      if (!tools.empty()) {
        DimTags out;
        std::vector<DimTags> out_map;
        occ::cut({{2, body}}, tools, out, out_map);
      }
      occ::synchronize();

      const double h_ref = settings.flaw_refinement_size_m;
      const double d_ref = settings.flaw_refinement_distance_m;
      gmsh::model::mesh::setSizeCallback([&](int, int, double x, double y, double) {
        if (!refine) return h_max;
        double d = std::numeric_limits<double>::infinity();
        for (const auto& poly : flaw_polygons) {
          for (std::size_t k = 0; k < poly.size(); ++k) {
            d = std::min(d, segment_distance({x, y}, poly[k], poly[(k + 1) % poly.size()]));
          }
        }
        return std::min(h_max, h_ref + (h_max - h_ref) * std::min(1.0, d / d_ref));
      });
      gmsh::model::mesh::generate(2);
      if (!options.msh_file.empty()) gmsh::write(options.msh_file.string());

      std::vector<double> parametric;
      gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, false, false);
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> element_tags, element_nodes;
      gmsh::model::mesh::getElements(types, element_tags, element_nodes, 2, -1);
      for (std::size_t k = 0; k < types.size(); ++k) {
        if (types[k] != 2) throw std::runtime_error("gmsh produced non-triangle elements");
        tri_nodes.insert(tri_nodes.end(), element_nodes[k].begin(), element_nodes[k].end());
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("gmsh meshing failed: ") + e.what());
    } catch (const std::string& e) {
      throw std::runtime_error("gmsh meshing failed: " + e);
    } catch (...) {
      throw std::runtime_error("gmsh meshing failed");
    }
  }
  if (tri_nodes.empty()) throw std::runtime_error("gmsh produced no triangles");

  // Compact numbering in gmsh's node order; drop nodes no triangle uses.
  std::map<std::size_t, std::size_t> tag_to_coord;
  for (std::size_t k = 0; k < node_tags.size(); ++k) tag_to_coord[node_tags[k]] = k;
  Mesh mesh;
  std::map<std::size_t, int> tag_to_vertex;
  auto vertex_of = [&](std::size_t tag) {
    auto it = tag_to_vertex.find(tag);
    if (it != tag_to_vertex.end()) return it->second;
    const std::size_t c = tag_to_coord.at(tag);
    const int index = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back({coords[3 * c], coords[3 * c + 1]});
    tag_to_vertex.emplace(tag, index);
    return index;
  };
  for (std::size_t k = 0; k + 2 < tri_nodes.size(); k += 3) {
    std::array<int, 3> t{vertex_of(tri_nodes[k]), vertex_of(tri_nodes[k + 1]),
                         vertex_of(tri_nodes[k + 2])};
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    if ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y) < 0.0) std::swap(t[1], t[2]);
    mesh.triangles.push_back(t);
  }

  // Spatial order: vertices by x (then y), triangles by their smallest new vertex number, so
  // that a block range and a vertex range of the same fraction cover about the same part of
  // the specimen (a thread of the block loop then mostly writes what the same thread of the
  // vertex loop reads, docs/solver.md "Threads"). Deterministic: same input, same order.
  {
    const int nv = static_cast<int>(mesh.vertices.size());
    std::vector<int> by_x(nv);
    std::iota(by_x.begin(), by_x.end(), 0);
    std::stable_sort(by_x.begin(), by_x.end(), [&](int a, int b) {
      const auto& pa = mesh.vertices[a];
      const auto& pb = mesh.vertices[b];
      return pa.x != pb.x ? pa.x < pb.x : pa.y < pb.y;
    });
    std::vector<int> renumber(nv);
    std::vector<data::Point2> sorted(nv);
    for (int k = 0; k < nv; ++k) {
      renumber[by_x[k]] = k;
      sorted[k] = mesh.vertices[by_x[k]];
    }
    mesh.vertices = std::move(sorted);
    for (auto& t : mesh.triangles) {
      for (int& v : t) v = renumber[v];
    }
    std::stable_sort(mesh.triangles.begin(), mesh.triangles.end(),
                     [](const std::array<int, 3>& a, const std::array<int, 3>& b) {
                       const int ma = std::min({a[0], a[1], a[2]});
                       const int mb = std::min({b[0], b[1], b[2]});
                       return ma < mb;
                     });
  }

  // Boundary edges: used by one triangle only (kept with the triangle's orientation).
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  }
  mesh.x_min = std::numeric_limits<double>::infinity();
  mesh.x_max = -mesh.x_min;
  for (const auto& v : mesh.vertices) {
    mesh.x_min = std::min(mesh.x_min, v.x);
    mesh.x_max = std::max(mesh.x_max, v.x);
  }
  const double tol = 0.05 * mesh.min_edge_length();
  const double length = mesh.x_max - mesh.x_min;
  const bool rectangle = specimen.outline.shape == data::OutlineShape::rectangle;
  auto at_incident = [&](const data::Point2& p) {
    return rectangle ? p.x - mesh.x_min < tol
                     : p.x - mesh.x_min <= options.end_zone_fraction * length;
  };
  auto at_transmitted = [&](const data::Point2& p) {
    return rectangle ? mesh.x_max - p.x < tol
                     : mesh.x_max - p.x <= options.end_zone_fraction * length;
  };
  std::vector<char> on_incident(mesh.vertices.size(), 0), on_transmitted(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (edge_count[{std::min(a, b), std::max(a, b)}] != 1) continue;
      const auto& pa = mesh.vertices[a];
      const auto& pb = mesh.vertices[b];
      const data::Point2 mid{0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y)};
      BoundaryEdge edge{a, b, BoundaryTag::flaw};
      // Both vertices on the outline: a chord's midpoint lies inside a disc by its sagitta
      // h^2 / (8 R), which exceeds `tol` when the smallest edge (at a flaw) is much shorter.
      (void)mid;
      if (outline_distance(specimen.outline, pa) < tol &&
          outline_distance(specimen.outline, pb) < tol) {
        edge.tag = BoundaryTag::outline;
        if (at_incident(pa) && at_incident(pb)) {
          edge.tag = BoundaryTag::incident_end;
          on_incident[a] = on_incident[b] = 1;
        } else if (at_transmitted(pa) && at_transmitted(pb)) {
          edge.tag = BoundaryTag::transmitted_end;
          on_transmitted[a] = on_transmitted[b] = 1;
        }
      }
      mesh.boundary_edges.push_back(edge);
    }
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (on_incident[v]) mesh.incident_end_vertices.push_back(static_cast<int>(v));
    if (on_transmitted[v]) mesh.transmitted_end_vertices.push_back(static_cast<int>(v));
  }
  return mesh;
}

}  // namespace kolsky::solver
