// The design as verify checks against it, and the maps between the toy frame and the plate.

#include "verify/verify.h"

#include <fmt/core.h>

#include <cmath>
#include <utility>

#include "mesh/mesh_reader.h"

namespace rolypoly::verify {

// Moments about the plate origin → moments about the toy origin, p_toy = Rᵀ(p − t).
mass::Moments plate_to_toy(const mass::Moments& plate, const RigidTransform& m) {
  mass::Moments shifted = plate.translated(-m.translation_mm);
  mass::Moments out;
  out.zeroth = shifted.zeroth;
  out.first = m.rotation.transpose() * shifted.first;
  out.second = m.rotation.transpose() * shifted.second * m.rotation;
  return out;
}

int upper_grid_cell(const record::DesignRecord& d, const RigidTransform& upper_to_plate,
                    const Vec3& plate_mm) {
  const Vec3 t = upper_to_plate.rotation.transpose() * (plate_mm - upper_to_plate.translation_mm);
  const Vec3 g = (t - d.grid.origin) / d.grid.cell_mm;
  const double i = std::floor(g.x()), j = std::floor(g.y()), k = std::floor(g.z());
  if (!(i >= 0 && j >= 0 && k >= 0 && i < d.grid.nx && j < d.grid.ny && k < d.grid.nz)) return -1;
  return static_cast<int>(i + d.grid.nx * (j + d.grid.ny * k));
}

PlateBox base_plate_box(const record::DesignRecord& design, const RigidTransform& base_to_plate) {
  const double r = design.base.shape.radius_mm, h = design.base.shape.height_mm();
  PlateBox box{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? r : -r, (corner & 2) ? r : -r, (corner & 4) ? h : 0.0);
    const Vec3 q = base_to_plate.rotation * p + base_to_plate.translation_mm;
    box.min_mm = box.min_mm.cwiseMin(q);
    box.max_mm = box.max_mm.cwiseMax(q);
  }
  box.min_mm -= Vec3::Constant(2.0);
  box.max_mm += Vec3::Constant(2.0);
  return box;
}

bool Design::base_axisymmetric() const {
  return !record.base.peg || record.base.peg->center_mm.norm() < 1e-3;
}

Design make_design(record::DesignRecord record, mesh::TriangleMesh upper_mesh,
                   mesh::TriangleMesh base_mesh) {
  Design d;
  d.hash = record::design_hash(record);
  d.record = std::move(record);
  d.upper_mesh = std::make_shared<const mesh::TriangleMesh>(std::move(upper_mesh));
  d.base_mesh = std::make_shared<const mesh::TriangleMesh>(std::move(base_mesh));
  return d;
}

Result<Design> load_design(const std::filesystem::path& design_json) {
  auto record = record::read_design_record(design_json);
  if (!record) return record.error();
  mesh::TriangleMesh meshes[2];
  const std::string files[2] = {record->upper.file, record->base.file};
  for (int k = 0; k < 2; ++k) {
    const std::filesystem::path mesh_path = design_json.parent_path() / files[k];
    auto m = mesh::read_mesh(mesh_path);
    if (!m)
      return make_error(ErrorCode::kIo,
                        fmt::format("the design's {} cannot be read ({}): verify fits the part "
                                    "meshes to the G-code, keep design.json with {} and {}",
                                    files[k], m.error().message, files[0], files[1]),
                        mesh_path.string());
    meshes[k] = std::move(*m);
  }
  return make_design(std::move(*record), std::move(meshes[0]), std::move(meshes[1]));
}

}  // namespace rolypoly::verify
