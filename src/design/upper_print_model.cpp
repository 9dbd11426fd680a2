#include "design/upper_print_model.h"

#include <algorithm>

#include "layer_model/printed_part.h"
#include "mass/infill_samples.h"
#include "mass/mass_properties.h"

namespace rolypoly::design {
namespace {

bool uses_layers(const DesignSettings& s) {
  return layer_model::rules_for_slicer(s.density.slicer) == layer_model::ShellRules::kPrusaSlicer;
}

}  // namespace

std::string shell_model(const DesignSettings& s) {
  return uses_layers(s) ? "prusa-slicer layers" : "3d shell";
}

double shell_lattice_mm(const DesignSettings& s, double height_mm) {
  if (s.lattice_mm > 0) return s.lattice_mm;
  if (uses_layers(s)) return s.print.layer_height_mm;
  return std::min(std::clamp(height_mm / 120.0, 0.3, 0.8), s.print.wall_thickness_mm());
}

PrintedUpper print_upper(const mesh::TriangleMesh& upper, const DesignSettings& s,
                         const mass::Grid& grid, double lattice_mm, const ProgressFn& progress) {
  PrintedUpper p;
  if (!uses_layers(s)) {
    const mass::ShellThickness shell{s.print.wall_thickness_mm(), s.print.top_thickness_mm(),
                                     s.print.bottom_thickness_mm()};
    p.solid = mass::solid_moments(upper);
    p.sparse =
        mass::bin_samples(mass::sample_infill(upper, Vec3::Zero(),
                                              std::min(lattice_mm, shell.wall_mm), shell, progress),
                          grid);
    return p;
  }
  const layer_model::PrintedPart printed =
      layer_model::print_part(upper, s.print, layer_model::ShellRules::kPrusaSlicer, progress);
  // The band where the infill overlaps the perimeters is laid twice, and thick bridges lay
  // more than a layer.
  p.solid = layer_model::solid_moments(printed) + layer_model::doubled_moments(printed) +
            layer_model::bridge_moments(printed);
  p.sparse = layer_model::sparse_moments(printed, grid);
  p.sparse_edge = layer_model::sparse_edge_moments(printed, grid);
  return p;
}

}  // namespace rolypoly::design
