#include "mesh/validate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "clean_triangles.h"
#include "mesh/self_intersections.h"
#include "orient.h"
#include "topology.h"
#include "weld.h"

namespace rolypoly::mesh {
namespace {

constexpr std::size_t kPlacesShown = 3;
constexpr std::size_t kMaxTriangles = 0xffffffffu / 3;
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

std::string list_vertices(const std::vector<std::uint32_t>& ids, const std::vector<Vec3>& v,
                          const PositionFormat& fmt_pos) {
  std::string s = ids.size() == 1 ? "vertex at " : "vertices at ";
  for (std::size_t i = 0; i < ids.size() && i < kPlacesShown; ++i)
    s += fmt::format("{}{}", i ? ", " : "", fmt_pos.point(v[ids[i]]));
  if (ids.size() > kPlacesShown) s += fmt::format(" and {} more", ids.size() - kPlacesShown);
  return s;
}

std::string list_triangles(const std::vector<std::uint32_t>& input_ids) {
  return (input_ids.size() == 1 ? "triangle " : "triangles ") + list_indices(input_ids);
}

// Kept items are in output numbering: translate to input triangle indices, ascending.
std::vector<std::uint32_t> to_input(const std::vector<std::uint32_t>& ids,
                                    const std::vector<std::uint32_t>& input_of) {
  std::vector<std::uint32_t> out;
  out.reserve(ids.size());
  for (const std::uint32_t t : ids) out.push_back(input_of[t]);
  std::sort(out.begin(), out.end());
  return out;
}

void add_split(ValidationReport& r, DefectKind kind, std::size_t fixed, std::string fixed_where,
               std::size_t left, std::string left_where) {
  if (fixed > 0) r.defects.push_back({kind, fixed, std::move(fixed_where), true});
  if (left > 0) r.defects.push_back({kind, left, std::move(left_where), false});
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

// 5. Orientation made consistent and outward, and the shells.
OrientationResult orient_and_report(const std::vector<Vec3>& vertices, Kept& k,
                                    const MeshTopology& topo, std::size_t input_parts,
                                    ValidationReport& r) {
  OrientationResult orient = orient_shells(vertices, k.triangles, topo);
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
  // Shells as the user sees them: triangles joined through edges, manifold or not. The
  // input's count leaves out triangles without area; when the repairs leave one shell, the
  // others were made of removed triangles (a back-to-back pair, say).
  r.shells = topo.parts;
  if (input_parts > 1 || r.shells > 1) {
    std::vector<std::uint32_t> sizes(r.shells, 0);
    for (const std::uint32_t p : topo.part_of) ++sizes[p];
    std::sort(sizes.begin(), sizes.end(), std::greater<>());
    const bool merged = r.shells <= 1;
    std::string where = merged ? fmt::format("{} left after removing triangles",
                                             plural(r.shells, "shell", "shells"))
                               : fmt::format("shells of {} triangles", list_indices(sizes));
    r.defects.push_back(
        {DefectKind::kSeveralShells, input_parts > 1 ? input_parts : r.shells, where, merged});
  }
  return orient;
}

// 6. Self-intersections of what is left (coincident triangles, which step 3 removed, count
// as repaired ones).
SelfIntersections report_self_intersections(const ValidationOptions& options, const Welded& w,
                                            const Kept& k, ValidationReport& r) {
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
  crossings = find_self_intersections(w.weld.vertices, k.triangles);
  if (crossings.pairs > 0) {
    std::string where = crossings.pairs == 1 ? "triangles " : "triangle pairs ";
    for (std::size_t i = 0; i < crossings.first_pairs.size() && i < kPlacesShown; ++i) {
      const std::uint32_t x = k.input_of[crossings.first_pairs[i].first];
      const std::uint32_t y = k.input_of[crossings.first_pairs[i].second];
      const std::uint32_t a = std::min(x, y), b = std::max(x, y);
      where += fmt::format("{}({}, {})", i ? ", " : "", a, b);
    }
    if (crossings.pairs > kPlacesShown)
      where += fmt::format(" and {} more", crossings.pairs - kPlacesShown);
    r.defects.push_back({DefectKind::kSelfIntersection, crossings.pairs, where, false});
  }
  return crossings;
}

// 7. The output keeps only referenced vertices, in order of first use.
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

// 8. Verdict: a closed solid, or the reason it is not and what to do.
void give_verdict(const MeshTopology& topo, const OrientationResult& orient,
                  const SelfIntersections& crossings, const TriangleMesh& out,
                  ValidationReport& r) {
  std::vector<std::string> fixes;
  if (topo.boundary_edges.size() > 0)
    fixes.push_back(fmt::format("close the {} (holes)", plural(topo.boundary_edges.size(),
                                                               "boundary edge", "boundary edges")));
  if (topo.nonmanifold_edges.size() > 0)
    fixes.push_back(fmt::format(
        "remove the fins or inner walls at {} (more than two triangles on an edge)",
        plural(topo.nonmanifold_edges.size(), "non-manifold edge", "non-manifold edges")));
  if (topo.nonmanifold_vertices.size() > 0)
    fixes.push_back(fmt::format(
        "separate or join the surfaces that touch at {}",
        plural(topo.nonmanifold_vertices.size(), "non-manifold vertex", "non-manifold vertices")));
  if (orient.conflicting_edges > 0)
    fixes.push_back(fmt::format("rebuild the non-orientable part ({} where the surface turns over)",
                                plural(orient.conflicting_edges, "edge", "edges")));
  if (crossings.pairs > 0)
    fixes.push_back(fmt::format(
        "merge the intersecting parts with a boolean union or remesh them ({} intersect)",
        plural(crossings.pairs, "triangle pair", "triangle pairs")));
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
  const Welded welded = weld_soup(soup, use, options.weld_tolerance_mm, r);
  soup = TriangleMesh{};  // release the soup's memory
  const std::vector<Vec3>& vertices = welded.weld.vertices;
  const PositionFormat pos_format = position_format(vertices);
  report_progress(progress, "validating", 0.15);

  Kept kept = drop_bad_triangles(welded, r);
  report_progress(progress, "validating", 0.25);

  const MeshTopology topo = analyse_topology(vertices.size(), kept.triangles);
  const std::size_t input_parts = report_topology(welded, kept, topo, pos_format, r);
  report_progress(progress, "validating", 0.4);

  const OrientationResult orient = orient_and_report(vertices, kept, topo, input_parts, r);
  report_progress(progress, "validating", 0.5);

  const SelfIntersections crossings = report_self_intersections(options, welded, kept, r);
  report_progress(progress, "validating", 0.95);

  result.mesh = compact(vertices, kept.triangles);
  const TriangleMesh& out = result.mesh;
  const std::size_t unused = vertices.size() - out.vertices.size();
  if (unused > 0)
    r.repairs.push_back(
        fmt::format("dropped {} no longer used", plural(unused, "vertex", "vertices")));
  r.output_triangles = out.triangles.size();
  r.output_vertices = out.vertices.size();

  give_verdict(topo, orient, crossings, out, r);
  report_progress(progress, "validating", 1.0);
  return result;
}

}  // namespace rolypoly::mesh
