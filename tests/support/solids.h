#pragma once
// Analytic test solids as closed, outward-oriented meshes.

#include "mesh/triangle_mesh.h"

namespace rolypoly::test {

mesh::TriangleMesh box_mesh(const Vec3& min, const Vec3& max);
mesh::TriangleMesh uv_sphere(double radius, int slices, int stacks);
// Solid paraboloid z = a(x²+y²), 0 ≤ z ≤ a r², closed by its flat top.
mesh::TriangleMesh paraboloid_mesh(double a, double r, int slices, int rings);
// Closed cylinder around the z axis from z0 to z1.
mesh::TriangleMesh cylinder_mesh(double radius, double z0, double z1, int slices);
// Both meshes' triangles in one mesh (shells not joined: they may overlap).
mesh::TriangleMesh merged(const mesh::TriangleMesh& a, const mesh::TriangleMesh& b);

}  // namespace rolypoly::test
