#pragma once
// The design folder: what `rolypoly design` writes (upper.stl, base.stl, toy.3mf,
// toy.cura.3mf, regions/*.stl with regions/regions.json, design.json) and reading it back into
// the plate it was written from, for `rolypoly slice`.
//
// design.json's "plate" entry (record::PlateRecord) says, for each object, its toy-frame →
// plate map (the G-code frame of both slicers' output), its own fill density and its
// modifiers (which region file, which density).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "design/design_toy.h"
#include "mesh/validate.h"
#include "record/design_record.h"
#include "record/make_record.h"
#include "slicer/plate.h"

namespace rolypoly::slicer {

// `region_files[i]` is the file of level i, relative to the design folder.
record::PlateRecord plate_record(const Plate& plate, const std::vector<std::string>& region_files);

// regions/regions.json: the region STLs (toy frame, like upper.stl) with their densities,
// for slicers that take modifier meshes by hand.
nlohmann::json regions_json(const Plate& plate, const std::vector<RegionLevel>& levels,
                            const std::vector<std::string>& region_files);

// The two parts placed for printing on the printer's bed: U on its cut face, L on its flat
// top (dome up, no supports), side by side.
std::vector<std::pair<std::string, mesh::TriangleMesh>> print_plate(
    const design::Design& design, const print_model::PrinterProfile& printer);

// Writes every file of the design folder into `folder` (created if missing), each file
// complete or not at all (core/atomic_file.h); when !files.printable only design.json.
Status write_design_folder(const design::Design& design, const record::DesignInputs& inputs,
                           const mesh::ValidationReport& validation,
                           const std::filesystem::path& folder,
                           const record::DesignFiles& files = {});

// Errors: kIo/kParse for a missing or malformed design.json or mesh, with the file named.
Result<Plate> read_design_plate(const std::filesystem::path& folder);

}  // namespace rolypoly::slicer
