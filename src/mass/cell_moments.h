#pragma once
// Exact volume and first moments of a closed solid's intersection with every grid cell.

#include <vector>

#include "mass/grid.h"
#include "mass/moments.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mass {

// Per cell (Grid::index order): ∫dV and ∫p dV over solid ∩ cell; `second` is left zero.
// The divergence theorem with F = (0, 0, G), ∂G/∂z = f restricted to a cell's slab:
// every triangle is clipped to the grid, each piece contributes G·n_z dA to its own cell
// and a constant slab integral to every cell below it in its column (suffix sums). The
// pieces' integrals are exact (degree-2 quadrature on planar pieces), so the cells sum to
// the whole solid's moments up to rounding. Precondition: the grid covers the mesh.
std::vector<Moments> cell_moments(const mesh::TriangleMesh& solid, const Grid& grid);

}  // namespace rolypoly::mass
