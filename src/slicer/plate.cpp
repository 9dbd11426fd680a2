#include "slicer/plate.h"

#include <fmt/core.h>

#include <algorithm>
#include <limits>

namespace rolypoly::slicer {

mesh::TriangleMesh transformed(const mesh::TriangleMesh& m, const RigidTransform& t) {
  mesh::TriangleMesh out = m;
  for (Vec3& p : out.vertices) p = t.apply(p);
  return out;
}

BuildVolumeFit build_volume_fit(const Vec3& u, const Vec3& b,
                                const print_model::PrinterProfile& printer, double gap_mm) {
  const double bx = printer.bed_x_mm, by = printer.bed_y_mm;
  auto pair_scale = [&](double along_bed, double across_bed, double u_along, double b_along,
                        double u_across, double b_across) {
    return std::min((along_bed - gap_mm) / (u_along + b_along),
                    across_bed / std::max(u_across, b_across));
  };
  const double sx = pair_scale(bx, by, u.x(), b.x(), u.y(), b.y());
  const double sy = pair_scale(by, bx, u.y(), b.y(), u.x(), b.x());
  BuildVolumeFit fit;
  fit.along_y = sx < 1.0 && sy > sx;
  const double s_bed = std::max(sx, sy);
  const double tallest = std::max(u.z(), b.z());
  const double s_height = printer.max_height_mm > 0 ? printer.max_height_mm / tallest
                                                    : std::numeric_limits<double>::infinity();
  fit.scale_to_fit = std::min(s_bed, s_height);
  if (s_height <= s_bed)
    fit.binding = fmt::format("the {} part is {:.1f} mm tall; the {} prints {:.0f} mm",
                              u.z() >= b.z() ? "upper" : "base", tallest, printer.name,
                              printer.max_height_mm);
  else
    fit.binding = fmt::format(
        "side by side the parts need {:.1f} × {:.1f} mm of the {} × {} mm bed of the {}{}",
        fit.along_y ? std::max(u.x(), b.x()) : u.x() + gap_mm + b.x(),
        fit.along_y ? u.y() + gap_mm + b.y() : std::max(u.y(), b.y()), bx, by, printer.name,
        s_height < 1.0
            ? fmt::format(", and the {} part is {:.1f} mm tall where it prints {:.0f} mm",
                          u.z() >= b.z() ? "upper" : "base", tallest, printer.max_height_mm)
            : "");
  return fit;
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
  const bool along_y = build_volume_fit(bu.size(), bb.size(), printer, gap_mm).along_y;
  const Vec3 centre(0.5 * printer.bed_x_mm, 0.5 * printer.bed_y_mm, 0.0);
  // Along the chosen axis the pair is centred; across it, each part is.
  const int k = along_y ? 1 : 0, across = along_y ? 0 : 1;
  const double total = bu.size()[k] + gap_mm + bb.size()[k];
  Vec3 tu = Vec3::Zero(), tb = Vec3::Zero();
  tu[k] = centre[k] - 0.5 * total - bu.min[k];
  tb[k] = centre[k] - 0.5 * total + bu.size()[k] + gap_mm - bb.min[k];
  tu[across] = centre[across] - 0.5 * (bu.min[across] + bu.max[across]);
  tb[across] = centre[across] - 0.5 * (bb.min[across] + bb.max[across]);
  tu.z() = -bu.min.z();
  tb.z() = -bb.min.z();
  p.upper.translation_mm += tu;
  p.base.translation_mm += tb;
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
