#include "weld.h"

#include "hash_mix.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace rolypoly::mesh {
namespace {

using detail::mix;

std::uint64_t bits_of(double x) {
  x += 0.0;  // -0 becomes +0, so the two weld together
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

std::uint64_t hash_position(const Vec3& p) {
  return mix(bits_of(p.x()) ^ mix(bits_of(p.y()) ^ mix(bits_of(p.z()))));
}

bool same_position(const Vec3& a, const Vec3& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

// Open-addressing set of welded vertices keyed by exact position.
class PositionTable {
 public:
  explicit PositionTable(std::size_t expected) {
    std::size_t size = 16;
    while (size < 2 * expected) size *= 2;
    slots_.assign(size, kNoVertex);
  }

  // The welded index of p, adding it to `welded` when new.
  std::uint32_t find_or_add(const Vec3& p, std::vector<Vec3>& welded) {
    if (2 * (welded.size() + 1) > slots_.size()) grow(welded);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash_position(p) & mask;; i = (i + 1) & mask) {
      const std::uint32_t id = slots_[i];
      if (id == kNoVertex) {
        slots_[i] = static_cast<std::uint32_t>(welded.size());
        welded.push_back(p);
        return slots_[i];
      }
      if (same_position(welded[id], p)) return id;
    }
  }

 private:
  void grow(const std::vector<Vec3>& welded) {
    slots_.assign(slots_.size() * 2, kNoVertex);
    const std::size_t mask = slots_.size() - 1;
    for (std::uint32_t id = 0; id < welded.size(); ++id) {
      std::size_t i = hash_position(welded[id]) & mask;
      while (slots_[i] != kNoVertex) i = (i + 1) & mask;
      slots_[i] = id;
    }
  }

  std::vector<std::uint32_t> slots_;
};

struct Cell {
  std::int64_t x, y, z;
  bool operator==(const Cell&) const = default;
};

struct CellHash {
  std::size_t operator()(const Cell& c) const {
    return mix(static_cast<std::uint64_t>(c.x) ^
               mix(static_cast<std::uint64_t>(c.y) ^ mix(static_cast<std::uint64_t>(c.z))));
  }
};

// Grid of cells of the tolerance's size: a vertex's partners lie in the 27 cells around it.
class ToleranceGrid {
 public:
  ToleranceGrid(double tolerance, std::size_t expected) : tolerance_(tolerance) {
    heads_.reserve(expected);
  }

  std::uint32_t find_or_add(const Vec3& p, std::vector<Vec3>& welded) {
    const Cell c = cell_of(p);
    std::uint32_t best = kNoVertex;
    double best_d2 = tolerance_ * tolerance_;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = heads_.find(Cell{c.x + dx, c.y + dy, c.z + dz});
          if (it == heads_.end()) continue;
          for (std::uint32_t id = it->second; id != kNoVertex; id = next_[id]) {
            const double d2 = (welded[id] - p).squaredNorm();
            if (d2 <= best_d2 && (best == kNoVertex || d2 < best_d2 || id < best)) {
              best = id;
              best_d2 = d2;
            }
          }
        }
    if (best != kNoVertex) return best;
    const auto id = static_cast<std::uint32_t>(welded.size());
    welded.push_back(p);
    auto [it, inserted] = heads_.try_emplace(c, id);
    next_.push_back(inserted ? kNoVertex : it->second);
    it->second = id;
    return id;
  }

 private:
  Cell cell_of(const Vec3& p) const {
    return Cell{static_cast<std::int64_t>(std::floor(p.x() / tolerance_)),
                static_cast<std::int64_t>(std::floor(p.y() / tolerance_)),
                static_cast<std::int64_t>(std::floor(p.z() / tolerance_))};
  }

  double tolerance_;
  std::unordered_map<Cell, std::uint32_t, CellHash> heads_;
  std::vector<std::uint32_t> next_;  // chain of welded vertices in the same cell
};

template <class Table>
void weld_with(Table& table, const std::vector<Vec3>& vertices,
               const std::vector<Triangle>& triangles, const std::vector<std::uint8_t>& use,
               WeldResult& out) {
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (!use[t]) continue;
    for (const std::uint32_t v : triangles[t]) {
      if (out.remap[v] != kNoVertex) continue;
      ++out.used_soup_vertices;
      out.remap[v] = table.find_or_add(vertices[v], out.vertices);
    }
  }
}

}  // namespace

WeldResult weld_vertices(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles,
                         const std::vector<std::uint8_t>& use, double tolerance_mm) {
  WeldResult out;
  out.remap.assign(vertices.size(), kNoVertex);
  const std::size_t expected = std::min(vertices.size(), 3 * triangles.size());

  // A tolerance below the spacing of doubles at the largest coordinate cannot merge
  // anything that exact welding would not, and its grid cells would overflow int64.
  double largest = 0.0;
  if (tolerance_mm > 0.0) {
    for (std::size_t t = 0; t < triangles.size(); ++t)
      if (use[t])
        for (const std::uint32_t v : triangles[t])
          largest = std::max(largest, vertices[v].cwiseAbs().maxCoeff());
  }
  if (std::isfinite(tolerance_mm) && tolerance_mm > 0.0 && largest / tolerance_mm < 0x1p52) {
    ToleranceGrid grid(tolerance_mm, expected / 4);
    weld_with(grid, vertices, triangles, use, out);
  } else {
    // STL soups repeat each position about six times: start small, grow on demand.
    PositionTable table(expected / 4);
    weld_with(table, vertices, triangles, use, out);
  }
  return out;
}

}  // namespace rolypoly::mesh
