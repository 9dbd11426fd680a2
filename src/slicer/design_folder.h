#pragma once
// The plate in design.json, and reading a design folder (design.json, upper.stl, base.stl,
// regions/*.stl) back into the plate it was written from, for `rolypoly slice`.
//
// design.json gains a "plate" entry: the bed, and for each object its toy-frame → plate
// map (p_plate = rotation · p_toy + translation_mm, the G-code frame of both slicers'
// output), its own fill density and its modifiers (which region file, which density).

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/result.h"
#include "slicer/plate.h"

namespace rolypoly::slicer {

nlohmann::json transform_json(const RigidTransform& t);
Result<RigidTransform> transform_from_json(const nlohmann::json& j);

// `region_files[i]` is the file of level i, relative to the design folder.
nlohmann::json plate_json(const Plate& plate, const std::vector<std::string>& region_files);

// regions/regions.json: the region STLs (toy frame, like upper.stl) with their densities,
// for slicers that take modifier meshes by hand.
nlohmann::json regions_json(const Plate& plate, const std::vector<RegionLevel>& levels,
                            const std::vector<std::string>& region_files);

// Errors: kIo/kParse for a missing or malformed design.json or mesh, with the file named.
Result<Plate> read_design_plate(const std::filesystem::path& folder);

}  // namespace rolypoly::slicer
