#include "slice_mesh.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "layer_threads.h"

namespace rolypoly::layer_model {
namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// Where the plane crosses one triangle: from the edge the triangle's boundary crosses
// downwards to the one it crosses upwards. With the triangle wound counter-clockwise seen
// from outside, that runs counter-clockwise around the material seen from above.
struct Segment {
  std::uint64_t from_edge, to_edge;
  ClipperLib::IntPoint from, to;
};

ClipperLib::IntPoint crossing(const Vec3& a, const Vec3& b, double z) {
  const double t = (z - a.z()) / (b.z() - a.z());
  return to_point(a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()));
}

// A vertex on the plane counts as above it, so every crossing is decided one way.
bool above(const Vec3& v, double z) { return v.z() >= z; }

std::vector<Segment> plane_segments(const mesh::TriangleMesh& m,
                                    const std::vector<std::uint32_t>& active, double z) {
  std::vector<Segment> out;
  out.reserve(active.size());
  for (std::uint32_t t : active) {
    const mesh::Triangle& tri = m.triangles[t];
    Segment s{};
    int found = 0;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t ia = tri[e], ib = tri[(e + 1) % 3];
      const Vec3& a = m.vertices[ia];
      const Vec3& b = m.vertices[ib];
      const bool up_a = above(a, z), up_b = above(b, z);
      if (up_a == up_b) continue;
      if (up_a) {  // the boundary goes down through the plane here
        s.from_edge = edge_key(ia, ib);
        s.from = crossing(a, b, z);
      } else {
        s.to_edge = edge_key(ia, ib);
        s.to = crossing(a, b, z);
      }
      ++found;
    }
    if (found == 2) out.push_back(s);
  }
  return out;
}

// The segments chained into loops through the mesh edges they share.
ClipperLib::Paths chain_loops(const std::vector<Segment>& segments) {
  std::unordered_map<std::uint64_t, std::uint32_t> starting_at;
  starting_at.reserve(segments.size() * 2);
  for (std::uint32_t i = 0; i < segments.size(); ++i) starting_at.emplace(segments[i].from_edge, i);
  std::vector<char> used(segments.size(), 0);
  ClipperLib::Paths loops;
  for (std::uint32_t first = 0; first < segments.size(); ++first) {
    if (used[first]) continue;
    ClipperLib::Path loop;
    std::uint32_t at = first;
    bool closed = false;
    while (true) {
      used[at] = 1;
      loop.push_back(segments[at].from);
      const auto next = starting_at.find(segments[at].to_edge);
      if (next == starting_at.end()) break;
      if (next->second == first) {
        closed = true;
        break;
      }
      if (used[next->second]) break;
      at = next->second;
    }
    if (closed && loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

// Cracks closed, then vertices within PrusaSlicer's G-code resolution (0.0125 mm) of their
// neighbours' line dropped: a fine mesh's sections carry a vertex every few hundredths of a
// millimetre, which every boolean and offset would otherwise walk (bunny_576k at 100 mm:
// design 31.5 s of CPU without, 8.4 s with; U's volume −0.04 %).
ClipperLib::Paths close_cracks(const ClipperLib::Paths& outline) {
  ClipperLib::Paths closed =
      offset_of(offset_of(union_of(outline), kClosingRadiusMm), -kClosingRadiusMm);
  ClipperLib::CleanPolygons(closed, kSimplifyMm * kUnitsPerMm);
  return closed;
}

}  // namespace

std::vector<ClipperLib::Paths> slice_mesh(const mesh::TriangleMesh& m,
                                          const std::vector<double>& slice_z,
                                          const ProgressFn& progress) {
  std::vector<ClipperLib::Paths> out(slice_z.size());
  if (m.empty() || slice_z.empty()) return out;
  std::vector<double> zmin(m.triangles.size()), zmax(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const mesh::Triangle& tri = m.triangles[t];
    zmin[t] = std::min({m.vertices[tri[0]].z(), m.vertices[tri[1]].z(), m.vertices[tri[2]].z()});
    zmax[t] = std::max({m.vertices[tri[0]].z(), m.vertices[tri[1]].z(), m.vertices[tri[2]].z()});
  }
  std::vector<std::uint32_t> by_bottom(m.triangles.size());
  std::iota(by_bottom.begin(), by_bottom.end(), 0u);
  std::sort(by_bottom.begin(), by_bottom.end(),
            [&](std::uint32_t a, std::uint32_t b) { return zmin[a] < zmin[b]; });
  std::vector<std::size_t> plane_order(slice_z.size());
  std::iota(plane_order.begin(), plane_order.end(), std::size_t{0});
  std::sort(plane_order.begin(), plane_order.end(),
            [&](std::size_t a, std::size_t b) { return slice_z[a] < slice_z[b]; });

  // Sweeps upwards, one over each run of planes, on its own thread: the triangles whose z
  // range holds the plane, in the order of their bottoms (as one sweep over all would have
  // them, so each plane's loops come in the same order).
  const std::size_t n_planes = plane_order.size();
  const std::vector<std::size_t> bounds = run_bounds(n_planes, threads_for(n_planes, 32));
  in_runs(bounds, [&](std::size_t run, std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> active;
    std::size_t next = 0;
    for (std::size_t n = begin; n < end; ++n) {
      const double z = slice_z[plane_order[n]];
      while (next < by_bottom.size() && zmin[by_bottom[next]] < z)
        active.push_back(by_bottom[next++]);
      std::erase_if(active, [&](std::uint32_t t) { return zmax[t] < z; });
      out[plane_order[n]] = close_cracks(chain_loops(plane_segments(m, active, z)));
      // The callback is the caller's, not safe to call from several threads: the first run
      // reports for all.
      if (run == 0 && (n - begin) % 32 == 0)
        report_progress(progress, "slicing layers",
                        static_cast<double>(n - begin) / static_cast<double>(end - begin));
    }
  });
  report_progress(progress, "slicing layers", 1.0);
  return out;
}

}  // namespace rolypoly::layer_model
