#include "kolsky/solver/crack_regions.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

#include "edge_copies.h"
#include "kolsky/data/error.h"
#include "kolsky/data/geometry.h"

namespace kolsky::solver {
namespace {

// Chord error of the feature polygons used for distances (m): far below any element size.
constexpr double kPolygonChordError = 1e-6;

double distance_to_polygon(const std::vector<data::Point2>& poly, data::Point2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const data::Point2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy)));
  }
  return best;
}

const data::Flaw& find_feature(const data::Specimen& s, const std::string& name,
                               const std::string& role, bool slot_only) {
  for (const auto& f : s.flaws) {
    if (data::flaw_name(f) != name) continue;
    if (slot_only && !std::holds_alternative<data::SlotFlaw>(f)) {
      throw data::InputError(
          "", 0, "specimen",
          "crack regions: the " + role + " '" + name + "' must be a [[specimen.slot]]");
    }
    return f;
  }
  throw data::InputError("", 0, "specimen",
                         "crack regions: no flaw named '" + name + "' for the " + role);
}

data::Point2 centre_of(const data::Flaw& f) {
  return std::visit([](const auto& flaw) { return flaw.centre_m; }, f);
}

}  // namespace

std::string crack_region_name(int region) {
  std::string name = "T";  // appended, not "T" + ...: GCC 12 warns falsely (-Wrestrict) on that
  name += std::to_string(region + 1);
  return name;
}

bool CrackRegionOptions::validate(std::string* message) const {
  if (perpendicular_flaw.empty() || hole.empty() || inclined_flaw.empty()) {
    if (message) *message = "crack regions need the names of all three features";
    return false;
  }
  return true;
}

CrackRegionGeometry crack_region_geometry(const data::Specimen& specimen,
                                          const CrackRegionOptions& options) {
  std::string message;
  if (!options.validate(&message)) throw data::InputError(message);
  const auto& perp = find_feature(specimen, options.perpendicular_flaw, "perpendicular flaw", true);
  const auto& hole = find_feature(specimen, options.hole, "hole", false);
  const auto& incl = find_feature(specimen, options.inclined_flaw, "inclined flaw", true);
  CrackRegionGeometry g;
  g.perpendicular_x_m = centre_of(perp).x;
  g.hole_x_m = centre_of(hole).x;
  g.inclined_x_m = centre_of(incl).x;
  if (!(g.perpendicular_x_m < g.hole_x_m && g.hole_x_m < g.inclined_x_m)) {
    throw data::InputError("", 0, "specimen",
                           "crack regions: the perpendicular flaw, the hole and the inclined "
                           "flaw must lie in this order from the incident end (centres at x = " +
                               std::to_string(g.perpendicular_x_m * 1e3) + ", " +
                               std::to_string(g.hole_x_m * 1e3) + ", " +
                               std::to_string(g.inclined_x_m * 1e3) + " mm)");
  }
  g.perpendicular_boundary = data::flaw_polygon(perp, kPolygonChordError);
  g.hole_boundary = data::flaw_polygon(hole, kPolygonChordError);
  g.inclined_boundary = data::flaw_polygon(incl, kPolygonChordError);
  return g;
}

int crack_region(const CrackRegionGeometry& g, data::Point2 p) {
  if (p.x < g.perpendicular_x_m) return 0;
  if (p.x < g.hole_x_m) {
    return distance_to_polygon(g.perpendicular_boundary, p) <=
                   distance_to_polygon(g.hole_boundary, p)
               ? 1
               : 2;
  }
  if (p.x < g.inclined_x_m) return 3;
  return 4;
}

int CrackRegionCounts::total() const {
  int n = 0;
  for (int r = 0; r < kNumCrackRegions; ++r) n += total(r);
  return n;
}

CrackRegionCounts count_crack_regions(const CrackRegionGeometry& geometry,
                                      const std::vector<CrackEvent>& cracks) {
  CrackRegionCounts c;
  c.first_time_s.fill(std::numeric_limits<double>::quiet_NaN());
  for (const CrackEvent& e : cracks) {
    const int r = crack_region(geometry, {e.x_m, e.y_m});
    (e.mode == FractureMode::shear ? c.shear : c.tension)[r] += 1;
    if (!(c.first_time_s[r] <= e.time_s)) c.first_time_s[r] = e.time_s;
  }
  return c;
}

CrackRegionLengths crack_region_lengths(const CrackRegionGeometry& geometry, const Model& model,
                                        const std::vector<CrackEvent>& cracks,
                                        const std::vector<float>& final_weight) {
  const int springs = model.num_springs();
  if (static_cast<int>(final_weight.size()) != springs) {
    throw std::invalid_argument("crack_region_lengths: " + std::to_string(final_weight.size()) +
                                " final weights for " + std::to_string(springs) + " semi-springs");
  }
  CrackRegionLengths l;
  for (const CrackEvent& e : cracks) {
    if (e.spring < 0 || e.spring >= springs) {
      throw std::invalid_argument("crack_region_lengths: crack event of semi-spring " +
                                  std::to_string(e.spring) + ", the model has " +
                                  std::to_string(springs));
    }
    const int r = crack_region(geometry, {e.x_m, e.y_m});
    const double length_m = 0.5 * model.edge_length[e.spring / 2];
    l.broken_m[r] += length_m;
    if (!(final_weight[e.spring] > 0.0f)) l.open_m[r] += length_m;
  }
  return l;
}

namespace {

// The features (perpendicular flaw, hole, inclined flaw: bits 0, 1, 2) a point lies within
// `reach_m` of; the exact distance only inside a feature's bounding box widened by the reach.
class FeatureReach {
 public:
  FeatureReach(const CrackRegionGeometry& g, double reach_m)
      : features_{&g.perpendicular_boundary, &g.hole_boundary, &g.inclined_boundary},
        reach_m_(reach_m) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    for (int f = 0; f < 3; ++f) {
      Box b{inf, inf, -inf, -inf};
      for (const data::Point2& q : *features_[f]) {
        b = {std::min(b.x0, q.x), std::min(b.y0, q.y), std::max(b.x1, q.x), std::max(b.y1, q.y)};
      }
      boxes_[f] = {b.x0 - reach_m, b.y0 - reach_m, b.x1 + reach_m, b.y1 + reach_m};
    }
  }
  std::uint8_t bits(data::Point2 p) const {
    std::uint8_t out = 0;
    for (int f = 0; f < 3; ++f) {
      const Box& b = boxes_[f];
      if (p.x < b.x0 || p.x > b.x1 || p.y < b.y0 || p.y > b.y1) continue;
      if (distance_to_polygon(*features_[f], p) <= reach_m_) out |= 1u << f;
    }
    return out;
  }

 private:
  struct Box {
    double x0, y0, x1, y1;
  };
  const std::vector<data::Point2>* features_[3];
  Box boxes_[3];
  double reach_m_;
};

// The three links, as the FeatureReach bits they need: perpendicular flaw and hole, hole and
// inclined flaw, the two flaws (the order of OpenCrackLinks and OpenCrackLinkTimes).
constexpr std::uint8_t kLinkBits[3] = {0b011, 0b110, 0b101};
bool links(std::uint8_t reached, int link) {
  return (reached & kLinkBits[link]) == kLinkBits[link];
}

struct OpenEdge {
  int v0, v1, region;  // mesh vertices; region of the midpoint
  double length_m;
  std::uint8_t reaches;  // FeatureReach bits of either end
};

OpenEdge open_edge(const CrackRegionGeometry& geometry, const Model& model,
                   const FeatureReach& reach, int e) {
  const detail::EdgeCopies c = detail::edge_copies(model, e);
  const data::Point2 p0{model.x0[c.a0], model.y0[c.a0]}, p1{model.x0[c.a1], model.y0[c.a1]};
  const data::Point2 mid{0.5 * (p0.x + p1.x), 0.5 * (p0.y + p1.y)};
  return {model.vertex[c.a0], model.vertex[c.a1], crack_region(geometry, mid), model.edge_length[e],
          static_cast<std::uint8_t>(reach.bits(p0) | reach.bits(p1))};
}

int vertex_count(const Model& model) {
  int n = 0;
  for (const int v : model.vertex) n = std::max(n, v + 1);
  return n;
}

// Union-find over the mesh vertices: open edges joined at shared vertices are one crack.
class VertexSets {
 public:
  explicit VertexSets(const Model& model) : VertexSets(vertex_count(model)) {}
  explicit VertexSets(int n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int size() const { return static_cast<int>(parent_.size()); }
  int find(int v) {
    while (parent_[v] != v) v = parent_[v] = parent_[parent_[v]];
    return v;
  }
  // The root of the joined set (the smaller root); `absorbed` the other one, -1 if none.
  int join(int a, int b, int* absorbed) {
    a = find(a);
    b = find(b);
    *absorbed = -1;
    if (a == b) return a;
    if (a > b) std::swap(a, b);
    parent_[b] = a;
    *absorbed = b;
    return a;
  }

 private:
  std::vector<int> parent_;
};

void check_lengths(const char* what, double min_length_m, double link_reach_m) {
  if (!(min_length_m >= 0.0) || !std::isfinite(min_length_m)) {
    throw std::invalid_argument(std::string(what) +
                                ": the minimum length must be finite and not negative");
  }
  if (!(link_reach_m >= 0.0) || !std::isfinite(link_reach_m)) {
    throw std::invalid_argument(std::string(what) +
                                ": the link reach must be finite and not negative");
  }
}

// The cracks of the open edges `open` (OpenCracks of open_cracks()).
OpenCracks gather_cracks(const Model& model, const OpenEdge* open, std::size_t count,
                         double min_length_m) {
  VertexSets sets(model);
  OpenCracks out;
  for (std::size_t i = 0; i < count; ++i) {
    int absorbed;
    sets.join(open[i].v0, open[i].v1, &absorbed);
    out.open_length_m[open[i].region] += open[i].length_m;
  }
  // Per crack (labelled by its root vertex): its length in each region, the features reached.
  std::vector<int> crack_of(sets.size(), -1);
  std::vector<std::array<double, kNumCrackRegions>> by_region;
  std::vector<std::uint8_t> reached;
  for (std::size_t i = 0; i < count; ++i) {
    const OpenEdge& o = open[i];
    int& id = crack_of[sets.find(o.v0)];
    if (id < 0) {
      id = static_cast<int>(by_region.size());
      by_region.push_back({});
      reached.push_back(0);
    }
    by_region[id][o.region] += o.length_m;
    reached[id] |= o.reaches;
  }
  for (std::size_t id = 0; id < by_region.size(); ++id) {
    const auto& lengths = by_region[id];
    const double total = std::accumulate(lengths.begin(), lengths.end(), 0.0);
    if (total < min_length_m) continue;
    const int region =
        static_cast<int>(std::max_element(lengths.begin(), lengths.end()) - lengths.begin());
    ++out.count[region];
    out.longest_m[region] = std::max(out.longest_m[region], total);
    out.links.perpendicular_hole += links(reached[id], 0) ? 1 : 0;
    out.links.hole_inclined += links(reached[id], 1) ? 1 : 0;
    out.links.perpendicular_inclined += links(reached[id], 2) ? 1 : 0;
  }
  return out;
}

void check_open_times(const char* what, const Model& model,
                      const std::vector<double>& open_time_s) {
  const int springs = model.num_springs();
  if (static_cast<int>(open_time_s.size()) != springs) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(open_time_s.size()) +
                                " open times for " + std::to_string(springs) + " semi-springs");
  }
}

// The open edges in the order they opened (the later of their two semi-springs' open times),
// then by edge, with those times.
std::vector<std::pair<double, OpenEdge>> edges_by_open_time(
    const CrackRegionGeometry& geometry, const Model& model, const FeatureReach& reach,
    const std::vector<double>& open_time_s) {
  std::vector<std::pair<double, int>> order;
  for (int e = 0; e < model.num_edges; ++e) {
    const double t = std::max(open_time_s[2 * e], open_time_s[2 * e + 1]);
    if (std::isfinite(t)) order.emplace_back(t, e);
  }
  std::sort(order.begin(), order.end());
  std::vector<std::pair<double, OpenEdge>> out;
  out.reserve(order.size());
  for (const auto& [t, e] : order) out.emplace_back(t, open_edge(geometry, model, reach, e));
  return out;
}

}  // namespace

OpenCracks open_cracks(const CrackRegionGeometry& geometry, const Model& model,
                       const std::vector<float>& final_weight, double min_length_m,
                       double link_reach_m) {
  const int springs = model.num_springs();
  if (static_cast<int>(final_weight.size()) != springs) {
    throw std::invalid_argument("open_cracks: " + std::to_string(final_weight.size()) +
                                " final weights for " + std::to_string(springs) + " semi-springs");
  }
  check_lengths("open_cracks", min_length_m, link_reach_m);
  const FeatureReach reach(geometry, link_reach_m);
  std::vector<OpenEdge> open;
  for (int e = 0; e < model.num_edges; ++e) {
    if (final_weight[2 * e] > 0.0f || final_weight[2 * e + 1] > 0.0f) continue;
    open.push_back(open_edge(geometry, model, reach, e));
  }
  return gather_cracks(model, open.data(), open.size(), min_length_m);
}

std::vector<OpenCracks> open_crack_history(const CrackRegionGeometry& geometry, const Model& model,
                                           const std::vector<double>& open_time_s,
                                           const std::vector<double>& times_s, double min_length_m,
                                           double link_reach_m) {
  check_open_times("open_crack_history", model, open_time_s);
  check_lengths("open_crack_history", min_length_m, link_reach_m);
  if (!std::is_sorted(times_s.begin(), times_s.end())) {
    throw std::invalid_argument("open_crack_history: the times must be in ascending order");
  }
  const FeatureReach reach(geometry, link_reach_m);
  const auto timed = edges_by_open_time(geometry, model, reach, open_time_s);
  std::vector<OpenEdge> open;
  open.reserve(timed.size());
  std::vector<OpenCracks> out;
  std::size_t next = 0;
  for (const double t : times_s) {
    while (next < timed.size() && timed[next].first <= t) open.push_back(timed[next++].second);
    out.push_back(gather_cracks(model, open.data(), open.size(), min_length_m));
  }
  return out;
}

OpenCrackLinkTimes open_crack_link_times(const CrackRegionGeometry& geometry, const Model& model,
                                         const std::vector<double>& open_time_s,
                                         double min_length_m, double link_reach_m) {
  check_open_times("open_crack_link_times", model, open_time_s);
  check_lengths("open_crack_link_times", min_length_m, link_reach_m);
  const FeatureReach reach(geometry, link_reach_m);
  // Grown edge by edge: per root vertex the crack's length and the features it reaches.
  VertexSets sets(model);
  std::vector<double> length_m(sets.size(), 0.0);
  std::vector<std::uint8_t> reached(sets.size(), 0);
  OpenCrackLinkTimes out;
  double* link_s[3] = {&out.perpendicular_hole_s, &out.hole_inclined_s,
                       &out.perpendicular_inclined_s};
  for (const auto& [t, o] : edges_by_open_time(geometry, model, reach, open_time_s)) {
    int absorbed;
    const int root = sets.join(o.v0, o.v1, &absorbed);
    if (absorbed >= 0) {
      length_m[root] += length_m[absorbed];
      reached[root] |= reached[absorbed];
    }
    length_m[root] += o.length_m;
    reached[root] |= o.reaches;
    if (length_m[root] < min_length_m) continue;
    for (int k = 0; k < 3; ++k) {
      if (std::isinf(*link_s[k]) && links(reached[root], k)) {
        *link_s[k] = t;
      }
    }
  }
  return out;
}

std::vector<OpenCrackChain> open_crack_chains(const std::vector<std::array<int, 2>>& edge_vertices,
                                              const std::vector<double>& edge_length_m,
                                              const std::vector<double>& open_time_s, double time_s,
                                              double min_length_m) {
  const std::size_t edges = edge_vertices.size();
  if (edge_length_m.size() != edges || open_time_s.size() != 2 * edges) {
    throw std::invalid_argument("open_crack_chains: " + std::to_string(edges) + " edges, " +
                                std::to_string(edge_length_m.size()) + " lengths and " +
                                std::to_string(open_time_s.size()) +
                                " open times (two per edge expected)");
  }
  check_lengths("open_crack_chains", min_length_m, 0.0);
  int vertices = 0;
  for (const auto& ev : edge_vertices) {
    if (ev[0] < 0 || ev[1] < 0) throw std::invalid_argument("open_crack_chains: negative vertex");
    vertices = std::max({vertices, ev[0] + 1, ev[1] + 1});
  }
  // Grown edge by edge in the order they opened (as open_crack_link_times()): per root vertex
  // the length so far and when it first reached min_length_m.
  std::vector<std::pair<double, int>> order;
  for (std::size_t e = 0; e < edges; ++e) {
    const double t = std::max(open_time_s[2 * e], open_time_s[2 * e + 1]);
    if (t <= time_s) order.emplace_back(t, static_cast<int>(e));
  }
  std::sort(order.begin(), order.end());
  constexpr double inf = std::numeric_limits<double>::infinity();
  VertexSets sets(vertices);
  std::vector<double> length(static_cast<std::size_t>(vertices), 0.0);
  std::vector<double> formed(static_cast<std::size_t>(vertices), inf);
  for (const auto& [t, e] : order) {
    const auto& ev = edge_vertices[static_cast<std::size_t>(e)];
    int absorbed;
    const auto root = static_cast<std::size_t>(sets.join(ev[0], ev[1], &absorbed));
    if (absorbed >= 0) {
      length[root] += length[static_cast<std::size_t>(absorbed)];
      formed[root] = std::min(formed[root], formed[static_cast<std::size_t>(absorbed)]);
    }
    length[root] += edge_length_m[static_cast<std::size_t>(e)];
    if (length[root] >= min_length_m) formed[root] = std::min(formed[root], t);
  }
  std::vector<int> chain_of(static_cast<std::size_t>(vertices), -1);
  std::vector<OpenCrackChain> out;
  std::vector<int> by_edge;
  for (const auto& [t, e] : order) by_edge.push_back(e);
  std::sort(by_edge.begin(), by_edge.end());
  for (const int e : by_edge) {
    const auto root =
        static_cast<std::size_t>(sets.find(edge_vertices[static_cast<std::size_t>(e)][0]));
    if (length[root] < min_length_m) continue;
    int& id = chain_of[root];
    if (id < 0) {
      id = static_cast<int>(out.size());
      out.push_back({{}, length[root], formed[root]});
    }
    out[static_cast<std::size_t>(id)].edges.push_back(e);
  }
  return out;
}

}  // namespace kolsky::solver
