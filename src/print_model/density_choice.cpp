#include "print_model/density_choice.h"

#include <fmt/core.h>

namespace rolypoly::print_model {

std::string measured_density_id(std::string_view slicer_prefix, const PrintProfile& print) {
  return fmt::format("{}_{}_{:g}n_{:g}l", slicer_prefix, print.infill_pattern, print.nozzle_mm,
                     print.layer_height_mm);
}

std::string resolve_density_id(const std::filesystem::path& profiles_dir,
                               std::string_view requested, const PrintProfile& print,
                               std::string_view slicer_prefix) {
  if (requested != "auto") return std::string(requested);
  const std::string measured = measured_density_id(slicer_prefix, print);
  std::error_code ec;
  if (std::filesystem::is_regular_file(profiles_dir / "density" / (measured + ".json"), ec))
    return measured;
  return "nominal";
}

}  // namespace rolypoly::print_model
