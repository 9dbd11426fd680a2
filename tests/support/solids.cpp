#include "support/solids.h"

#include <cmath>
#include <cstdint>

namespace rolypoly::test {

mesh::TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi) {
  mesh::TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

mesh::TriangleMesh uv_sphere(double radius, int slices, int stacks) {
  mesh::TriangleMesh m;
  m.vertices.emplace_back(0, 0, -radius);
  for (int j = 1; j < stacks; ++j) {
    const double phi = M_PI * j / stacks - M_PI / 2;
    for (int i = 0; i < slices; ++i) {
      const double th = 2 * M_PI * i / slices;
      m.vertices.emplace_back(radius * std::cos(phi) * std::cos(th),
                              radius * std::cos(phi) * std::sin(th), radius * std::sin(phi));
    }
  }
  m.vertices.emplace_back(0, 0, radius);
  const auto ring = [slices](int j, int i) { return 1u + (j - 1) * slices + (i % slices); };
  const std::uint32_t top = static_cast<std::uint32_t>(m.vertices.size() - 1);
  for (int i = 0; i < slices; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j + 1 < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      m.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)});
      m.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)});
    }
  for (int i = 0; i < slices; ++i)
    m.triangles.push_back({top, ring(stacks - 1, i), ring(stacks - 1, i + 1)});
  return m;
}

mesh::TriangleMesh paraboloid_mesh(double a, double r, int slices, int rings) {
  mesh::TriangleMesh m;
  m.vertices.emplace_back(0, 0, 0);
  for (int j = 1; j <= rings; ++j) {
    const double rho = r * j / rings;
    for (int i = 0; i < slices; ++i) {
      const double th = 2 * M_PI * i / slices;
      m.vertices.emplace_back(rho * std::cos(th), rho * std::sin(th), a * rho * rho);
    }
  }
  const std::uint32_t lid = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0, 0, a * r * r);
  const auto ring = [slices](int j, int i) { return 1u + (j - 1) * slices + (i % slices); };
  for (int i = 0; i < slices; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < slices; ++i) {
      m.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)});
      m.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)});
    }
  for (int i = 0; i < slices; ++i) m.triangles.push_back({lid, ring(rings, i), ring(rings, i + 1)});
  return m;
}

mesh::TriangleMesh cylinder_mesh(double radius, double z0, double z1, int slices) {
  mesh::TriangleMesh m;
  for (int i = 0; i < slices; ++i) {
    const double th = 2 * M_PI * i / slices;
    m.vertices.emplace_back(radius * std::cos(th), radius * std::sin(th), z0);
    m.vertices.emplace_back(radius * std::cos(th), radius * std::sin(th), z1);
  }
  const std::uint32_t bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0, 0, z0);
  m.vertices.emplace_back(0, 0, z1);
  for (int i = 0; i < slices; ++i) {
    const std::uint32_t b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * ((i + 1) % slices), t1 = b1 + 1;
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
    m.triangles.push_back({bottom, b1, b0});
    m.triangles.push_back({bottom + 1, t0, t1});
  }
  return m;
}

mesh::TriangleMesh merged(const mesh::TriangleMesh& a, const mesh::TriangleMesh& b) {
  mesh::TriangleMesh m = a;
  const auto offset = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (mesh::Triangle t : b.triangles)
    m.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return m;
}

}  // namespace rolypoly::test
