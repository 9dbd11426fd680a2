#include "mesh/validate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "clean_triangles.h"
#include "hole_fill.h"
#include "mesh/self_intersections.h"
#include "orient.h"
#include "shell_union.h"
#include "split_vertices.h"
#include "topology.h"
#include "weld.h"

namespace rolypoly::mesh {
namespace {

constexpr std::size_t kPlacesShown = 3;
constexpr std::size_t kHolesListed = 10;  // filled holes reported one by one; the rest summed
constexpr std::size_t kMaxTriangles = 0xffffffffu / 3;
// input_of of a triangle the repairs made (a hole's patch, the union of overlapping shells).
constexpr std::uint32_t kAdded = 0xffffffffu;
constexpr const char* kEditors = "in a mesh editor such as Blender's 3D-Print toolbox or MeshLab";

// "12, 40, 77 and 9 more": the first of `total` indices.
std::string list_indices(const std::vector<std::uint32_t>& ids, std::size_t total) {
  std::string s;
  std::size_t shown = 0;
  for (; shown < ids.size() && shown < kPlacesShown; ++shown)
    s += fmt::format("{}{}", shown ? ", " : "", ids[shown]);
  if (total > shown) s += fmt::format(" and {} more", total - shown);
  return s;
}

std::string list_indices(const std::vector<std::uint32_t>& ids) {
  return list_indices(ids, ids.size());
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

// Three significant digits, without an exponent: 2590, 2.59, 0.0259.
std::string sig3(double x) {
  if (!(std::abs(x) > 0) || !std::isfinite(x)) return fmt::format("{}", x);
  const int digits = std::clamp(2 - static_cast<int>(std::floor(std::log10(std::abs(x)))), 0, 12);
  return fmt::format("{:.{}f}", x, digits);
}

// Positions in mm with enough decimals to tell vertices of this model apart.
class PositionFormat {
 public:
  explicit PositionFormat(double extent_mm) {
    const double resolution = extent_mm / 100.0;
    decimals_ = resolution > 0 && std::isfinite(resolution)
                    ? std::clamp(static_cast<int>(std::ceil(-std::log10(resolution))), 2, 9)
                    : 2;
  }
  std::string point(const Vec3& p) const {
    return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", p.x(), decimals_, p.y(), decimals_, p.z(),
                       decimals_);
  }

 private:
  int decimals_ = 2;
};

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return std::uint64_t{a} << 32 | b;
}

std::vector<std::uint64_t> edge_keys(const std::vector<EdgeRef>& edges,
                                     const std::vector<Triangle>& triangles) {
  std::vector<std::uint64_t> keys;
  keys.reserve(edges.size());
  for (const EdgeRef& e : edges) {
    const Triangle& t = triangles[e.triangle];
    keys.push_back(edge_key(t[e.edge], t[(e.edge + 1) % 3]));
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

template <class T>
std::vector<T> minus(const std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

std::string list_edges(const std::vector<std::uint64_t>& keys, const std::vector<Vec3>& v,
                       const PositionFormat& fmt_pos) {
  std::string s = keys.size() == 1 ? "edge " : "edges ";
  for (std::size_t i = 0; i < keys.size() && i < kPlacesShown; ++i)
    s += fmt::format("{}{}-{}", i ? ", " : "", fmt_pos.point(v[keys[i] >> 32]),
                     fmt_pos.point(v[keys[i] & 0xffffffffu]));
  if (keys.size() > kPlacesShown) s += fmt::format(" and {} more", keys.size() - kPlacesShown);
  return s;
}

// "(1.00, 2.00, 3.00), (…), (…)" and, apart, " and 9 more": the first of the vertices.
std::pair<std::string, std::string> list_points(const std::vector<std::uint32_t>& ids,
                                                const std::vector<Vec3>& v,
                                                const PositionFormat& fmt_pos) {
  std::string s;
  for (std::size_t i = 0; i < ids.size() && i < kPlacesShown; ++i)
    s += fmt::format("{}{}", i ? ", " : "", fmt_pos.point(v[ids[i]]));
  return {s, ids.size() > kPlacesShown ? fmt::format(" and {} more", ids.size() - kPlacesShown)
                                       : std::string()};
}

std::string list_vertices(const std::vector<std::uint32_t>& ids, const std::vector<Vec3>& v,
                          const PositionFormat& fmt_pos) {
  const auto [points, more] = list_points(ids, v, fmt_pos);
  return (ids.size() == 1 ? "vertex at " : "vertices at ") + points + more;
}

std::string list_triangles(const std::vector<std::uint32_t>& input_ids) {
  return (input_ids.size() == 1 ? "triangle " : "triangles ") + list_indices(input_ids);
}

// Kept items are in output numbering: translate to input triangle indices, ascending.
std::vector<std::uint32_t> to_input(const std::vector<std::uint32_t>& ids,
                                    const std::vector<std::uint32_t>& input_of) {
  std::vector<std::uint32_t> out;
  out.reserve(ids.size());
  for (const std::uint32_t t : ids)
    if (input_of[t] != kAdded) out.push_back(input_of[t]);
  std::sort(out.begin(), out.end());
  return out;
}

void add_split(ValidationReport& r, DefectKind kind, std::size_t fixed, std::string fixed_where,
               std::size_t left, std::string left_where) {
  if (fixed > 0) r.defects.push_back({kind, fixed, std::move(fixed_where), true});
  if (left > 0) r.defects.push_back({kind, left, std::move(left_where), false});
}

// A later repair mends part of what is left of a kind: its unrepaired entry becomes the
// part mended and the part still left, in its place.
void split_unrepaired(ValidationReport& r, DefectKind kind, std::size_t fixed,
                      std::string fixed_where, std::size_t left, std::string left_where) {
  auto at = std::find_if(r.defects.begin(), r.defects.end(),
                         [kind](const Defect& d) { return d.kind == kind && !d.repaired; });
  assert(at != r.defects.end() && at->count == fixed + left && "the entry split must exist");
  std::vector<Defect> parts;
  if (fixed > 0) parts.push_back({kind, fixed, std::move(fixed_where), true});
  if (left > 0) parts.push_back({kind, left, std::move(left_where), false});
  at = r.defects.erase(at);
  r.defects.insert(at, parts.begin(), parts.end());
}

// "(2, 16), (2, 17), (2, 20) and 15 more": pairs of kept triangles by their input indices
// ("new" for a triangle a repair made), the first of `total`.
std::string list_pairs(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                       const std::vector<std::uint32_t>& input_of, std::size_t total) {
  const auto name = [&](std::uint32_t t) {
    return input_of[t] == kAdded ? std::string("new") : std::to_string(input_of[t]);
  };
  std::string s;
  std::size_t shown = 0;
  for (; shown < pairs.size() && shown < kPlacesShown; ++shown) {
    const std::uint32_t x = input_of[pairs[shown].first], y = input_of[pairs[shown].second];
    const bool in_order = x <= y;
    s += fmt::format("{}({}, {})", shown ? ", " : "",
                     name(in_order ? pairs[shown].first : pairs[shown].second),
                     name(in_order ? pairs[shown].second : pairs[shown].first));
  }
  if (total > shown) s += fmt::format(" and {} more", total - shown);
  return s;
}

// Joins phrases as "a, b and c".
std::string join_and(const std::vector<std::string>& parts) {
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) s += i + 1 == parts.size() ? " and " : ", ";
    s += parts[i];
  }
  return s;
}

}  // namespace

const char* to_string(DefectKind kind) {
  switch (kind) {
    case DefectKind::kNonFinite:
      return "non-finite or missing vertex";
    case DefectKind::kDuplicateVertices:
      return "duplicate vertices";
    case DefectKind::kDegenerateTriangle:
      return "degenerate triangle";
    case DefectKind::kDuplicateTriangle:
      return "duplicate triangle";
    case DefectKind::kOpenBoundary:
      return "open boundary";
    case DefectKind::kNonManifoldEdge:
      return "non-manifold edge";
    case DefectKind::kNonManifoldVertex:
      return "non-manifold vertex";
    case DefectKind::kInconsistentOrientation:
      return "inconsistent orientation";
    case DefectKind::kInverted:
      return "inverted";
    case DefectKind::kSelfIntersection:
      return "self-intersection";
    case DefectKind::kSeveralShells:
      return "several shells";
  }
  return "unknown defect";
}

std::size_t ValidationReport::count(DefectKind kind) const {
  std::size_t n = 0;
  for (const Defect& d : defects)
    if (d.kind == kind) n += d.count;
  return n;
}

bool ValidationReport::has_unrepaired(DefectKind kind) const {
  return std::any_of(defects.begin(), defects.end(),
                     [kind](const Defect& d) { return d.kind == kind && !d.repaired; });
}

namespace {

// 1. Triangles must index existing, finite vertices: which ones are used.
std::vector<std::uint8_t> usable_triangles(const TriangleMesh& soup, ValidationReport& r) {
  const std::size_t nv = soup.vertices.size();
  std::vector<std::uint8_t> finite(nv);
  for (std::size_t v = 0; v < nv; ++v) finite[v] = soup.vertices[v].allFinite();
  std::vector<std::uint8_t> use(soup.triangles.size(), 1);
  std::vector<std::uint32_t> bad;
  for (std::uint32_t t = 0; t < soup.triangles.size(); ++t) {
    for (const std::uint32_t v : soup.triangles[t])
      if (v >= nv || !finite[v]) use[t] = 0;
    if (!use[t]) bad.push_back(t);
  }
  if (!bad.empty()) {
    r.defects.push_back({DefectKind::kNonFinite, bad.size(), list_triangles(bad), true});
    r.repairs.push_back(fmt::format("removed {} with non-finite or missing vertices",
                                    plural(bad.size(), "triangle", "triangles")));
  }
  return use;
}

// 2. The used triangles on welded vertices, each with the input triangle it came from.
struct Welded {
  WeldResult weld;
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> input;
};

Welded weld_soup(const TriangleMesh& soup, const std::vector<std::uint8_t>& use,
                 double tolerance_mm, ValidationReport& r) {
  Welded w{weld_vertices(soup.vertices, soup.triangles, use, tolerance_mm), {}, {}};
  const WeldResult& weld = w.weld;
  if (weld.merged() > 0) {
    std::vector<std::uint32_t> merged;  // soup vertices that joined an earlier one
    std::vector<std::uint8_t> seen(weld.vertices.size(), 0);
    for (std::uint32_t v = 0; v < soup.vertices.size() && merged.size() < kPlacesShown; ++v) {
      const std::uint32_t to = weld.remap[v];
      if (to == kNoVertex) continue;
      if (seen[to]) merged.push_back(v);
      seen[to] = 1;
    }
    const std::string where = (weld.merged() == 1 ? "vertex " : "vertices ") +
                              list_indices(merged, weld.merged()) + " of the input";
    r.defects.push_back({DefectKind::kDuplicateVertices, weld.merged(), where, true});
    r.repairs.push_back(
        fmt::format("welded {}", plural(weld.merged(), "duplicate vertex", "duplicate vertices")));
  }
  w.triangles.reserve(soup.triangles.size());
  for (std::uint32_t t = 0; t < soup.triangles.size(); ++t) {
    if (!use[t]) continue;
    const Triangle& s = soup.triangles[t];
    w.triangles.push_back({weld.remap[s[0]], weld.remap[s[1]], weld.remap[s[2]]});
    w.input.push_back(t);
  }
  return w;
}

// Places are printed to a precision that suits the model's size.
PositionFormat position_format(const std::vector<Vec3>& vertices) {
  double extent = 0.0;
  if (!vertices.empty()) {
    Vec3 lo = vertices[0], hi = vertices[0];
    for (const Vec3& p : vertices) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    extent = (hi - lo).maxCoeff();
  }
  return PositionFormat(extent);
}

// 3. The triangles left after dropping degenerate and coincident ones.
struct Kept {
  CleanedTriangles cleaned;
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> input_of;  // kept triangle → input triangle
};

Kept drop_bad_triangles(const Welded& w, ValidationReport& r) {
  const std::vector<std::uint8_t> all(w.triangles.size(), 1);
  Kept k{clean_triangles(w.weld.vertices, w.triangles, all), {}, {}};
  const CleanedTriangles& cleaned = k.cleaned;
  if (!cleaned.degenerate.empty()) {
    const auto ids = to_input(cleaned.degenerate, w.input);
    r.defects.push_back({DefectKind::kDegenerateTriangle, ids.size(), list_triangles(ids), true});
    r.repairs.push_back(fmt::format(
        "removed {}", plural(ids.size(), "degenerate triangle", "degenerate triangles")));
  }
  if (!cleaned.duplicate.empty()) {
    const auto ids = to_input(cleaned.duplicate, w.input);
    r.defects.push_back({DefectKind::kDuplicateTriangle, ids.size(), list_triangles(ids), true});
    r.repairs.push_back(fmt::format(
        "removed {}",
        plural(cleaned.removed_duplicates, "duplicate triangle", "duplicate triangles")));
  }
  for (std::uint32_t t = 0; t < w.triangles.size(); ++t) {
    if (!cleaned.keep[t]) continue;
    k.triangles.push_back(w.triangles[t]);
    k.input_of.push_back(w.input[t]);
  }
  return k;
}

// 4. Topology, counted before the triangle repairs (what the input has) and after them
// (`topo`, what is left). Returns the input's shell count.
std::size_t report_topology(const Welded& w, const Kept& k, const MeshTopology& topo,
                            const PositionFormat& pos_format, ValidationReport& r) {
  const std::vector<Vec3>& vertices = w.weld.vertices;
  const bool removed_any = k.triangles.size() != w.triangles.size();
  const MeshTopology before =
      removed_any ? analyse_topology(vertices.size(), w.triangles) : MeshTopology{};
  const std::vector<Triangle>& before_triangles = removed_any ? w.triangles : k.triangles;
  const MeshTopology& b = removed_any ? before : topo;

  const auto open_after = edge_keys(topo.boundary_edges, k.triangles);
  const auto open_fixed = minus(edge_keys(b.boundary_edges, before_triangles), open_after);
  add_split(r, DefectKind::kOpenBoundary, open_fixed.size(),
            list_edges(open_fixed, vertices, pos_format), open_after.size(),
            list_edges(open_after, vertices, pos_format));

  const auto nm_after = edge_keys(topo.nonmanifold_edges, k.triangles);
  const auto nm_fixed = minus(edge_keys(b.nonmanifold_edges, before_triangles), nm_after);
  add_split(r, DefectKind::kNonManifoldEdge, nm_fixed.size(),
            list_edges(nm_fixed, vertices, pos_format), nm_after.size(),
            list_edges(nm_after, vertices, pos_format));

  const auto nmv_fixed = minus(b.nonmanifold_vertices, topo.nonmanifold_vertices);
  add_split(r, DefectKind::kNonManifoldVertex, nmv_fixed.size(),
            list_vertices(nmv_fixed, vertices, pos_format), topo.nonmanifold_vertices.size(),
            list_vertices(topo.nonmanifold_vertices, vertices, pos_format));
  return b.parts;
}

// 5. Non-manifold vertices split, one vertex per fan of triangles around them. Returns, per
// vertex added, the vertex it copies.
std::vector<std::uint32_t> split_nonmanifold_vertices(std::vector<Vec3>& vertices, Kept& k,
                                                      const MeshTopology& topo,
                                                      const PositionFormat& pos_format,
                                                      ValidationReport& r) {
  const std::vector<std::uint32_t>& split = topo.nonmanifold_vertices;
  if (split.empty()) return {};
  std::vector<std::uint32_t> copy_of = split_fans(vertices, k.triangles, split);
  split_unrepaired(r, DefectKind::kNonManifoldVertex, split.size(),
                   list_vertices(split, vertices, pos_format), 0, "");
  const auto [points, more] = list_points(split, vertices, pos_format);
  r.repairs.push_back(fmt::format(
      "split {} at {} mm{}", plural(split.size(), "non-manifold vertex", "non-manifold vertices"),
      points, more));
  return copy_of;
}

// What the hole filling left, for the verdict.
struct HolesLeft {
  double bound_mm = 0.0;
  std::size_t over_bound = 0;    // larger than the bound
  std::size_t no_inside = 0;     // the patch would be too much of its shell
  std::size_t not_fillable = 0;  // no patch that keeps the surface manifold
};

// 6. Holes under the bound (ValidationOptions) closed by patches on their own vertices.
HolesLeft fill_holes(const ValidationOptions& options, const std::vector<Vec3>& vertices, Kept& k,
                     const MeshTopology& topo, const PositionFormat& pos_format,
                     ValidationReport& r) {
  HolesLeft left;
  if (topo.boundary_edges.empty() || !(options.max_hole_extent_share > 0)) return left;
  const HoleFilling filling = fill_small_holes(
      vertices, k.triangles, topo, {options.max_hole_extent_share, options.max_hole_area_share});
  left.bound_mm = options.max_hole_extent_share * filling.model_diagonal_mm;
  std::vector<std::uint64_t> filled_edges;
  std::vector<const Hole*> filled;
  for (const Hole& h : filling.holes) {
    switch (h.outcome) {
      case HoleOutcome::kFilled:
        filled.push_back(&h);
        for (std::size_t i = 0; i < h.loop.size(); ++i)
          filled_edges.push_back(edge_key(h.loop[i], h.loop[(i + 1) % h.loop.size()]));
        break;
      case HoleOutcome::kTooLarge:
        ++left.over_bound;
        break;
      case HoleOutcome::kTooMuchOfItsShell:
        ++left.no_inside;
        break;
      case HoleOutcome::kNotFillable:
        ++left.not_fillable;
        break;
    }
  }
  if (filled.empty()) return left;
  std::sort(filled_edges.begin(), filled_edges.end());
  const auto open = minus(edge_keys(topo.boundary_edges, k.triangles), filled_edges);

  std::string where = filled.size() == 1 ? "hole of " : "holes of ";
  for (std::size_t i = 0; i < filled.size() && i < kPlacesShown; ++i)
    where += fmt::format("{}{} edges at {}", i ? ", " : "", filled[i]->loop.size(),
                         pos_format.point(filled[i]->centre));
  if (filled.size() > kPlacesShown)
    where += fmt::format(" and {} more", filled.size() - kPlacesShown);
  split_unrepaired(r, DefectKind::kOpenBoundary, filled_edges.size(), where, open.size(),
                   list_edges(open, vertices, pos_format));

  const double diagonal = filling.model_diagonal_mm;
  for (std::size_t i = 0; i < filled.size() && i < kHolesListed; ++i) {
    const Hole& h = *filled[i];
    r.repairs.push_back(fmt::format(
        "filled a hole of {} edges at {} mm, {} mm across ({} % of the model's {} mm diagonal; "
        "holes up to {} % are filled), adding {} mm² of surface",
        h.loop.size(), pos_format.point(h.centre), sig3(h.extent_mm),
        sig3(100 * h.extent_mm / diagonal), sig3(diagonal),
        sig3(100 * options.max_hole_extent_share), sig3(h.area_mm2)));
  }
  if (filled.size() > kHolesListed) {
    std::size_t edges = 0;
    double area = 0.0;
    for (std::size_t i = kHolesListed; i < filled.size(); ++i) {
      edges += filled[i]->loop.size();
      area += filled[i]->area_mm2;
    }
    r.repairs.push_back(fmt::format("filled {} smaller holes ({} edges), adding {} mm² of surface",
                                    filled.size() - kHolesListed, edges, sig3(area)));
  }
  k.triangles.insert(k.triangles.end(), filling.patches.begin(), filling.patches.end());
  k.input_of.insert(k.input_of.end(), filling.patches.size(), kAdded);
  return left;
}

// 7. Self-intersections of what is left (coincident triangles, which step 3 removed, count
// as repaired ones), on the vertices as welded (the copies of a split vertex are one vertex
// here: the fans that met there only touch), counted by part.
SelfIntersections report_self_intersections(const ValidationOptions& options, const Welded& w,
                                            const Kept& k, const std::vector<Vec3>& vertices,
                                            const std::vector<std::uint32_t>& copy_of,
                                            const MeshTopology& topo, ValidationReport& r) {
  SelfIntersections crossings;
  if (!options.check_self_intersections) return crossings;
  const CleanedTriangles& cleaned = k.cleaned;
  if (cleaned.coincident_pairs > 0) {
    std::string where = "coincident triangles ";
    for (std::size_t i = 0; i < cleaned.first_coincident.size() && i < kPlacesShown; ++i)
      where += fmt::format("{}({}, {})", i ? ", " : "", w.input[cleaned.first_coincident[i].first],
                           w.input[cleaned.first_coincident[i].second]);
    if (cleaned.coincident_pairs > kPlacesShown)
      where += fmt::format(" and {} more", cleaned.coincident_pairs - kPlacesShown);
    r.defects.push_back({DefectKind::kSelfIntersection, cleaned.coincident_pairs, where, true});
  }
  if (k.triangles.empty()) return crossings;
  if (copy_of.empty()) {
    crossings =
        find_self_intersections(vertices, k.triangles, CandidateSearch::kAuto, &topo.part_of);
  } else {
    const std::size_t welded_count = vertices.size() - copy_of.size();
    std::vector<Triangle> unsplit = k.triangles;
    for (Triangle& t : unsplit)
      for (std::uint32_t& v : t)
        if (v >= welded_count) v = copy_of[v - welded_count];
    crossings = find_self_intersections(vertices, unsplit, CandidateSearch::kAuto, &topo.part_of);
  }
  if (crossings.pairs > 0) {
    std::string where = crossings.pairs == 1 ? "triangles " : "triangle pairs ";
    where += list_pairs(crossings.first_pairs, k.input_of, crossings.pairs);
    r.defects.push_back({DefectKind::kSelfIntersection, crossings.pairs, where, false});
  }
  return crossings;
}

// 8. Orientation made consistent and outward. Shells that cross another shell are solids
// of their own (the union below, or the slicer's, makes them one).
OrientationResult orient_and_report(const std::vector<Vec3>& vertices, Kept& k,
                                    const MeshTopology& topo, const SelfIntersections& crossings,
                                    ValidationReport& r) {
  std::vector<std::uint8_t> crossing;
  if (!crossings.part_pairs.empty()) {
    std::vector<std::uint8_t> part_crosses(topo.parts, 0);
    for (const PartPair& p : crossings.part_pairs)
      if (p.a != p.b) part_crosses[p.a] = part_crosses[p.b] = 1;
    crossing.resize(k.triangles.size());
    for (std::size_t t = 0; t < k.triangles.size(); ++t)
      crossing[t] = topo.part_of[t] != kNoTriangle && part_crosses[topo.part_of[t]];
  }
  OrientationResult orient = orient_shells(vertices, k.triangles, topo, crossing);
  if (!orient.reoriented.empty()) {
    const auto ids = to_input(orient.reoriented, k.input_of);
    r.defects.push_back(
        {DefectKind::kInconsistentOrientation, ids.size(), list_triangles(ids), true});
    r.repairs.push_back(fmt::format("reoriented {}", plural(ids.size(), "triangle", "triangles")));
  }
  if (orient.conflicting_edges > 0) {
    const auto ids = to_input(orient.conflict_triangles, k.input_of);
    r.defects.push_back({DefectKind::kInconsistentOrientation, orient.conflicting_edges,
                         "non-orientable at " + list_triangles(ids), false});
  }
  if (!orient.inverted.empty()) {
    std::vector<std::uint32_t> sizes;
    for (const std::uint32_t s : orient.inverted) sizes.push_back(orient.shells.size[s]);
    std::string where = orient.inverted.size() == 1
                            ? fmt::format("shell of {} triangles", sizes[0])
                            : fmt::format("shells of {} triangles", list_indices(sizes));
    r.defects.push_back({DefectKind::kInverted, orient.inverted.size(), where, true});
    r.repairs.push_back(fmt::format(
        "flipped {}", plural(orient.inverted.size(), "inverted shell", "inverted shells")));
  }
  return orient;
}

double signed_volume(const std::vector<Vec3>& v, const std::vector<Triangle>& triangles) {
  if (triangles.empty()) return 0.0;
  const Vec3 o = v[triangles[0][0]];
  double sum = 0.0;
  for (const Triangle& t : triangles) sum += (v[t[0]] - o).dot((v[t[1]] - o).cross(v[t[2]] - o));
  return sum / 6.0;
}

// What joining overlapping shells left, for the verdict.
struct CrossingsLeft {
  std::size_t pairs = 0;
  std::vector<std::string> failures;  // why groups of shells could not be joined
  bool changed = false;               // some shells were replaced by their union
};

// 9. Closed shells that intersect one another (but not themselves) replaced by their union,
// the solid a slicer prints from them.
CrossingsLeft join_overlapping_shells(std::vector<Vec3>& vertices, Kept& k,
                                      const MeshTopology& topo, const OrientationResult& orient,
                                      const SelfIntersections& crossings, ValidationReport& r) {
  CrossingsLeft left{crossings.pairs, {}, false};
  if (crossings.pairs == 0) return left;
  const std::size_t parts = topo.parts;
  // Parts that cannot be joined: open, with fins, non-orientable, or intersecting themselves.
  std::vector<std::uint8_t> unfit(parts, 0);
  for (const EdgeRef& e : topo.boundary_edges) unfit[topo.part_of[e.triangle]] = 1;
  for (const std::uint32_t t : topo.nonmanifold_edge_triangles) unfit[topo.part_of[t]] = 1;
  for (const std::uint32_t t : orient.conflict_triangles) unfit[topo.part_of[t]] = 1;
  std::vector<std::uint32_t> group(parts);
  std::iota(group.begin(), group.end(), 0u);
  const auto root = [&](std::uint32_t p) {
    while (group[p] != p) p = group[p] = group[group[p]];
    return p;
  };
  for (const PartPair& p : crossings.part_pairs) {
    if (p.a == p.b) unfit[p.a] = 1;
    const std::uint32_t ra = root(p.a), rb = root(p.b);
    if (ra != rb) group[std::max(ra, rb)] = std::min(ra, rb);
  }
  std::vector<std::uint8_t> group_unfit(parts, 0);
  std::vector<std::size_t> group_pairs(parts, 0);
  for (std::uint32_t p = 0; p < parts; ++p) group_unfit[root(p)] |= unfit[p];
  for (const PartPair& p : crossings.part_pairs) group_pairs[root(p.a)] += p.pairs;

  std::vector<std::vector<std::uint32_t>> members(parts);  // triangles per part
  for (std::uint32_t t = 0; t < k.triangles.size(); ++t)
    if (topo.part_of[t] != kNoTriangle) members[topo.part_of[t]].push_back(t);
  std::vector<std::uint8_t> joined_group(parts, 0), removed(k.triangles.size(), 0);
  std::size_t joined_pairs = 0;
  for (std::uint32_t g = 0; g < parts; ++g) {
    if (root(g) != g || group_pairs[g] == 0) continue;
    if (group_unfit[g]) {
      left.failures.push_back("intersect themselves or are not closed");
      continue;
    }
    std::vector<std::vector<Triangle>> shells;
    double shells_volume = 0.0;
    for (std::uint32_t p = g; p < parts; ++p) {
      if (root(p) != g) continue;
      std::vector<Triangle> shell;
      for (const std::uint32_t t : members[p]) shell.push_back(k.triangles[t]);
      shells_volume += signed_volume(vertices, shell);
      shells.push_back(std::move(shell));
    }
    ShellUnion u = union_of_shells(vertices, shells);
    if (u.joined && std::any_of(u.triangles.begin(), u.triangles.end(), [&](const Triangle& t) {
          return are_collinear(u.vertices[t[0]], u.vertices[t[1]], u.vertices[t[2]]);
        })) {
      u.joined = false;
      u.failure = "have a union with triangles without area, once rounded to double";
    } else if (u.joined && find_self_intersections(u.vertices, u.triangles).pairs > 0) {
      u.joined = false;
      u.failure = "have a union that intersects itself, once rounded to double";
    }
    if (!u.joined) {
      left.failures.push_back(u.failure);
      continue;
    }
    const double union_volume = signed_volume(u.vertices, u.triangles);
    r.repairs.push_back(fmt::format(
        "{} overlapping shells joined into one solid; union volume {} mm³, overlap {} mm³",
        shells.size(), sig3(union_volume), sig3(shells_volume - union_volume)));
    joined_group[g] = 1;
    joined_pairs += group_pairs[g];
    for (std::uint32_t p = g; p < parts; ++p)
      if (root(p) == g)
        for (const std::uint32_t t : members[p]) removed[t] = 1;
    const auto base = static_cast<std::uint32_t>(vertices.size());
    vertices.insert(vertices.end(), u.vertices.begin(), u.vertices.end());
    for (const Triangle& t : u.triangles) {
      k.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
      k.input_of.push_back(kAdded);
      removed.push_back(0);
    }
  }
  if (joined_pairs == 0) return left;

  // The pairs shown, each with the entry it belongs to now.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> fixed_shown, left_shown;
  for (const auto& pair : crossings.first_pairs)
    (joined_group[root(topo.part_of[pair.first])] ? fixed_shown : left_shown).push_back(pair);
  left.pairs = crossings.pairs - joined_pairs;
  split_unrepaired(r, DefectKind::kSelfIntersection, joined_pairs,
                   "triangle pairs " + list_pairs(fixed_shown, k.input_of, joined_pairs),
                   left.pairs, "triangle pairs " + list_pairs(left_shown, k.input_of, left.pairs));
  std::size_t kept = 0;
  for (std::size_t t = 0; t < k.triangles.size(); ++t) {
    if (removed[t]) continue;
    k.triangles[kept] = k.triangles[t];
    k.input_of[kept] = k.input_of[t];
    ++kept;
  }
  k.triangles.resize(kept);
  k.input_of.resize(kept);
  left.changed = true;
  return left;
}

// 10. The shells of the output, against the input's: triangles joined through edges,
// manifold or not. The input's count leaves out triangles without area; when the repairs
// leave one shell, the others were made of removed triangles (a back-to-back pair, say) or
// joined into one solid.
void report_shells(const MeshTopology& topo, std::size_t input_parts, ValidationReport& r) {
  r.shells = topo.parts;
  if (input_parts <= 1 && r.shells <= 1) return;
  std::vector<std::uint32_t> sizes(r.shells, 0);
  for (const std::uint32_t p : topo.part_of)
    if (p != kNoTriangle) ++sizes[p];
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  const bool merged = r.shells <= 1;
  std::string where =
      merged ? fmt::format("{} left after the repairs", plural(r.shells, "shell", "shells"))
             : fmt::format("shells of {} triangles", list_indices(sizes));
  r.defects.push_back(
      {DefectKind::kSeveralShells, input_parts > 1 ? input_parts : r.shells, where, merged});
}

std::size_t unused_vertices(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  std::vector<std::uint8_t> used(vertex_count, 0);
  std::size_t count = vertex_count;
  for (const Triangle& t : triangles)
    for (const std::uint32_t v : t) {
      count -= !used[v];
      used[v] = 1;
    }
  return count;
}

// 11. The output keeps only referenced vertices, in order of first use.
TriangleMesh compact(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles) {
  std::vector<std::uint32_t> out_index(vertices.size(), kNoVertex);
  TriangleMesh out;
  out.triangles.reserve(triangles.size());
  for (Triangle t : triangles) {
    for (std::uint32_t& v : t) {
      if (out_index[v] == kNoVertex) {
        out_index[v] = static_cast<std::uint32_t>(out.vertices.size());
        out.vertices.push_back(vertices[v]);
      }
      v = out_index[v];
    }
    out.triangles.push_back(t);
  }
  return out;
}

// 12. Verdict: a closed solid, or the reason it is not and what to do.
void give_verdict(const MeshTopology& topo, const OrientationResult& orient, const HolesLeft& holes,
                  const CrossingsLeft& crossings, const ValidationOptions& options,
                  const TriangleMesh& out, ValidationReport& r) {
  std::vector<std::string> fixes;
  if (topo.boundary_edges.size() > 0) {
    std::vector<std::string> why;
    if (holes.over_bound > 0)
      why.push_back(
          fmt::format("{} larger than the {} mm ({} % of the model's diagonal) up to "
                      "which holes are filled here",
                      plural(holes.over_bound, "hole", "holes"), sig3(holes.bound_mm),
                      sig3(100 * options.max_hole_extent_share)));
    if (holes.no_inside > 0)
      why.push_back(fmt::format(
          "{} whose patch would be more than {} % of its shell's surface (no inside to close)",
          plural(holes.no_inside, "hole", "holes"), sig3(100 * options.max_hole_area_share)));
    if (holes.not_fillable > 0)
      why.push_back(fmt::format("{} that no patch closes without touching the surface",
                                plural(holes.not_fillable, "hole", "holes")));
    fixes.push_back(
        fmt::format("close the {} (holes{})",
                    plural(topo.boundary_edges.size(), "boundary edge", "boundary edges"),
                    why.empty() ? "" : ": " + join_and(why)));
  }
  if (topo.nonmanifold_edges.size() > 0)
    fixes.push_back(fmt::format(
        "remove the fins or inner walls at {} (more than two triangles on an edge)",
        plural(topo.nonmanifold_edges.size(), "non-manifold edge", "non-manifold edges")));
  if (orient.conflicting_edges > 0)
    fixes.push_back(fmt::format("rebuild the non-orientable part ({} where the surface turns over)",
                                plural(orient.conflicting_edges, "edge", "edges")));
  if (crossings.pairs > 0) {
    std::vector<std::string> why = crossings.failures;
    std::sort(why.begin(), why.end());
    why.erase(std::unique(why.begin(), why.end()), why.end());
    fixes.push_back(fmt::format(
        "merge the intersecting parts with a boolean union or remesh them ({} intersect{})",
        plural(crossings.pairs, "triangle pair", "triangle pairs"),
        why.empty() ? "" : "; the shells could not be joined here: they " + join_and(why)));
  }
  if (out.triangles.empty()) {
    r.reason = r.input_triangles == 0
                   ? "The mesh has no triangles; export the model again with its faces."
                   : "No usable triangle is left after removing the degenerate, duplicate and "
                     "non-finite ones; export the model again from its source.";
  } else if (!fixes.empty()) {
    r.reason = "The mesh is not a closed solid; " + join_and(fixes) + " " + kEditors + ".";
  } else {
    r.is_solid = true;
  }
}

}  // namespace

ValidatedMesh validate_and_repair(TriangleMesh soup, const ValidationOptions& options,
                                  const ProgressFn& progress) {
  ValidatedMesh result;
  ValidationReport& r = result.report;
  r.input_triangles = soup.triangles.size();
  report_progress(progress, "validating", 0.0);

  // Corners are numbered 3 t + c in 32 bits.
  if (soup.triangles.size() > kMaxTriangles) {
    r.reason = fmt::format(
        "The mesh has {} triangles, more than the {} this tool handles; simplify it first "
        "(e.g. Blender's Decimate modifier or MeshLab's quadric edge collapse).",
        soup.triangles.size(), kMaxTriangles);
    report_progress(progress, "validating", 1.0);
    return result;
  }

  const std::vector<std::uint8_t> use = usable_triangles(soup, r);
  Welded welded = weld_soup(soup, use, options.weld_tolerance_mm, r);
  soup = TriangleMesh{};  // release the soup's memory
  // The welded vertices, then the copies of split vertices, then the unions' vertices.
  std::vector<Vec3>& vertices = welded.weld.vertices;
  const PositionFormat pos_format = position_format(vertices);
  report_progress(progress, "validating", 0.15);

  Kept kept = drop_bad_triangles(welded, r);
  report_progress(progress, "validating", 0.25);

  MeshTopology topo = analyse_topology(vertices.size(), kept.triangles);
  const std::size_t input_parts = report_topology(welded, kept, topo, pos_format, r);
  report_progress(progress, "validating", 0.35);

  const std::vector<std::uint32_t> copy_of =
      split_nonmanifold_vertices(vertices, kept, topo, pos_format, r);
  const std::size_t before_fill = kept.triangles.size();
  const HolesLeft holes = fill_holes(options, vertices, kept, topo, pos_format, r);
  if (!copy_of.empty() || kept.triangles.size() != before_fill)
    topo = analyse_topology(vertices.size(), kept.triangles);
  report_progress(progress, "validating", 0.4);

  const SelfIntersections crossings =
      report_self_intersections(options, welded, kept, vertices, copy_of, topo, r);
  report_progress(progress, "validating", 0.85);

  const OrientationResult orient = orient_and_report(vertices, kept, topo, crossings, r);
  // Counted before the union, which replaces the vertices of the shells it joins.
  const std::size_t unused = unused_vertices(vertices.size(), kept.triangles);
  const CrossingsLeft crossings_left =
      join_overlapping_shells(vertices, kept, topo, orient, crossings, r);
  if (crossings_left.changed) topo = analyse_topology(vertices.size(), kept.triangles);
  report_shells(topo, input_parts, r);
  report_progress(progress, "validating", 0.95);

  result.mesh = compact(vertices, kept.triangles);
  const TriangleMesh& out = result.mesh;
  if (unused > 0)
    r.repairs.push_back(
        fmt::format("dropped {} no longer used", plural(unused, "vertex", "vertices")));
  r.output_triangles = out.triangles.size();
  r.output_vertices = out.vertices.size();

  give_verdict(topo, orient, holes, crossings_left, options, out, r);
  report_progress(progress, "validating", 1.0);
  return result;
}

}  // namespace rolypoly::mesh
