#pragma once
// Which measured-density profile a design uses (README "Designing a toy", --density-profile):
// "auto" picks the curve measured with the slicer the toy will be sliced with, for the print
// profile's infill pattern, nozzle and layer height, when one ships in profiles/density/.

#include <filesystem>
#include <string>
#include <string_view>

#include "print_model/profiles.h"

namespace rolypoly::print_model {

// The slicers whose measured curves ship, by the prefix of their profile ids.
inline constexpr std::string_view kPrusaSlicerDensityPrefix = "prusaslicer";
inline constexpr std::string_view kCuraEngineDensityPrefix = "curaengine";

// "<slicer>_<pattern>_<nozzle>n_<layer height>l", e.g. prusaslicer_gyroid_0.4n_0.2l.
std::string measured_density_id(std::string_view slicer_prefix, const PrintProfile& print);

// `requested` unless it is "auto"; for "auto", measured_density_id when that profile exists
// in `profiles_dir`, else "nominal" (the unmeasured mapping, labelled as such).
std::string resolve_density_id(const std::filesystem::path& profiles_dir,
                               std::string_view requested, const PrintProfile& print,
                               std::string_view slicer_prefix = kPrusaSlicerDensityPrefix);

}  // namespace rolypoly::print_model
