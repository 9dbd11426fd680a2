#include "slicer/plate.h"

#include <fmt/core.h>

#include <algorithm>

namespace rolypoly::slicer {

mesh::TriangleMesh transformed(const mesh::TriangleMesh& m, const RigidTransform& t) {
  mesh::TriangleMesh out = m;
  for (Vec3& p : out.vertices) p = t.apply(p);
  return out;
}

Placement place_on_bed(const mesh::TriangleMesh& upper_toy, const mesh::TriangleMesh& base_toy,
                       double base_height_mm, const print_model::PrinterProfile& printer,
                       double gap_mm) {
  Placement p;
  p.upper.translation_mm = Vec3(0, 0, -base_height_mm);
  // A half turn about x keeps the orientation (a mirror would turn the mesh inside out).
  p.base.rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  p.base.translation_mm = Vec3(0, 0, base_height_mm);
  const mesh::BoundingBox bu = mesh::bounding_box(transformed(upper_toy, p.upper));
  const mesh::BoundingBox bb = mesh::bounding_box(transformed(base_toy, p.base));
  const double total = bu.size().x() + gap_mm + bb.size().x();
  const double x0 = 0.5 * (printer.bed_x_mm - total), yc = 0.5 * printer.bed_y_mm;
  p.upper.translation_mm += Vec3(x0 - bu.min.x(), yc - 0.5 * (bu.min.y() + bu.max.y()), -bu.min.z());
  p.base.translation_mm += Vec3(x0 + bu.size().x() + gap_mm - bb.min.x(),
                             yc - 0.5 * (bb.min.y() + bb.max.y()), -bb.min.z());
  return p;
}

Plate make_plate(const mesh::TriangleMesh& upper_toy, const mesh::TriangleMesh& base_toy,
                 const std::vector<RegionLevel>& levels, const Placement& placement,
                 const print_model::PrintProfile& print, const print_model::PrinterProfile& printer,
                 double default_percent) {
  Plate plate;
  plate.print = print;
  plate.printer = printer;
  std::size_t own = levels.size();
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (own == levels.size() || levels[i].infill_volume_mm3 > levels[own].infill_volume_mm3 ||
        (levels[i].infill_volume_mm3 == levels[own].infill_volume_mm3 &&
         levels[i].nominal_percent < levels[own].nominal_percent))
      own = i;
  }
  PlateObject upper{"upper",
                    transformed(upper_toy, placement.upper),
                    placement.upper,
                    own < levels.size() ? levels[own].nominal_percent : default_percent,
                    own < levels.size() ? static_cast<int>(own) : -1,
                    {},
                    std::nullopt};
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (i == own) continue;
    upper.modifiers.push_back({fmt::format("infill {:.1f} %", levels[i].nominal_percent),
                               levels[i].nominal_percent, i,
                               transformed(levels[i].region, placement.upper)});
  }
  plate.objects.push_back(std::move(upper));
  plate.objects.push_back(
      {"base", transformed(base_toy, placement.base), placement.base, 100.0, -1, {}, std::nullopt});
  return plate;
}

bool Plate::parts_differ_in_material() const {
  const print_model::Material* first = nullptr;
  for (const PlateObject& o : objects) {
    if (!o.material) continue;
    if (!first) {
      first = &*o.material;
    } else if (o.material->id != first->id ||
               o.material->printed_density_g_cm3() != first->printed_density_g_cm3()) {
      return true;
    }
  }
  return false;
}

bool Plate::carries_materials() const {
  if (parts_differ_in_material()) return true;
  for (const PlateObject& o : objects)
    if (o.material && o.material->extrusion_multiplier != 1.0) return true;
  return false;
}

Status check_fits_bed(const Plate& plate) {
  constexpr double kSlack = 1e-6;
  for (const PlateObject& o : plate.objects) {
    const mesh::BoundingBox b = mesh::bounding_box(o.mesh);
    if (b.min.x() < -kSlack || b.min.y() < -kSlack || b.max.x() > plate.printer.bed_x_mm + kSlack ||
        b.max.y() > plate.printer.bed_y_mm + kSlack)
      return make_error(
          ErrorCode::kInfeasible,
          fmt::format("the {} part spans x {:.1f}..{:.1f}, y {:.1f}..{:.1f} mm: it does not fit "
                      "the {} × {} mm bed of {}; design a smaller toy (--height)",
                      o.name, b.min.x(), b.max.x(), b.min.y(), b.max.y(), plate.printer.bed_x_mm,
                      plate.printer.bed_y_mm, plate.printer.name));
    if (plate.printer.max_height_mm > 0 && b.max.z() > plate.printer.max_height_mm + kSlack)
      return make_error(
          ErrorCode::kInfeasible,
          fmt::format("the {} part is {:.1f} mm tall, more than the {:.0f} mm {} can print", o.name,
                      b.max.z(), plate.printer.max_height_mm, plate.printer.name));
  }
  return ok_status();
}

}  // namespace rolypoly::slicer
