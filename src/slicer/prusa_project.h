#pragma once
// The plate as a PrusaSlicer/OrcaSlicer 3MF (toy.3mf). Each plate object is one 3MF
// object whose single <mesh> holds all its volumes (the part, then one ParameterModifier
// volume per modifier), vertices in plate coordinates and an identity build transform;
// Metadata/Slic3r_PE_model.config gives each object its settings (the print profile the
// mass model assumed, and its fill density) and each volume its triangle range, type and
// fill density. `slic3rpe:Version3mf` is always written: without it PrusaSlicer moves only
// the first volume by a build transform (docs/slicers.md).
//
// No print, printer or filament config is written when both parts are one filament at flow
// 1: opening the file keeps the user's presets, and only the per-object settings override them.
// Otherwise (docs/materials.md) Metadata/Slic3r_PE.config, the project configuration, gives one
// extruder per filament with its density, flow, type, temperatures and notes, the printer's
// bed and height, and each object names its extruder: PrusaSlicer 2.5 reads it on the command
// line and in the GUI (as "; key = value" lines, the format of its G-code footer).

#include <optional>
#include <string>

#include "core/result.h"
#include "slicer/plate.h"

namespace rolypoly::slicer {

// Errors: kInvalidArgument for an object without triangles or a non-finite coordinate,
// kInvalidArgument/kUnsupported for an infill pattern PrusaSlicer lacks.
Result<std::string> prusa_model_xml(const Plate& plate);      // 3D/3dmodel.model
Result<std::string> prusa_config_xml(const Plate& plate);     // Metadata/Slic3r_PE_model.config
Result<std::string> prusa_project_bytes(const Plate& plate);  // the whole zip
// Metadata/Slic3r_PE.config when the plate carries materials (Plate::carries_materials),
// else nothing; and each object's extruder, 1-based (1 for all when they share a filament).
std::optional<std::string> prusa_project_config(const Plate& plate);
int prusa_object_extruder(const Plate& plate, std::size_t object);

}  // namespace rolypoly::slicer
