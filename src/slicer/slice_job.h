#pragma once
// Command lines for slicing a plate with the real slicer binaries. The library only builds
// the job (program, arguments, environment, the STL files it needs); the CLI writes the
// inputs to a temporary folder and runs it.
//
// PrusaSlicer reads toy.3mf itself (modifiers can only come inside a 3MF) with
// --dont-arrange, so the G-code frame is the plate's; the printer's bed and a first layer
// as high as the others are given on the command line (the objects' own settings in the
// 3MF win over the command line anyway).
//
// CuraEngine takes STL only and evaluates no formula: each mesh gets every derived
// setting (slicer_settings.h). It puts an STL's origin at the bed centre, so the STL files
// are the plate meshes shifted by minus the bed centre: the G-code frame is then the
// plate's too.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/result.h"
#include "mesh/triangle_mesh.h"
#include "slicer/plate.h"

namespace rolypoly::slicer {

enum class SlicerKind { kPrusaSlicer, kCuraEngine };

// "prusa-slicer" / "cura-engine"; kInvalidArgument for anything else.
Result<SlicerKind> parse_slicer_kind(std::string_view name);
// The binary's usual name and the Debian package that ships it.
std::string default_program(SlicerKind kind);
std::string debian_package(SlicerKind kind);

struct StlInput {
  std::string file_name;  // inside the work folder
  mesh::TriangleMesh mesh;
};

struct SliceJob {
  std::string program;
  std::vector<std::string> args;                         // without the program
  std::vector<std::pair<std::string, std::string>> env;  // added to the environment
  std::vector<StlInput> inputs;                          // to be written into the work folder first
};

struct PrusaJobOptions {
  std::filesystem::path project_3mf;  // toy.3mf
  std::filesystem::path output_gcode;
  std::optional<std::filesystem::path> config_ini;  // the user's printer/filament (--load)
  std::string program = "prusa-slicer";
};
SliceJob prusa_slicer_job(const Plate& plate, const PrusaJobOptions& options);

struct CuraJobOptions {
  std::filesystem::path work_dir;  // where the STL inputs go
  std::filesystem::path output_gcode;
  std::filesystem::path definitions_dir = "/usr/share/cura/resources/definitions";
  std::filesystem::path extruders_dir = "/usr/share/cura/resources/extruders";
  std::string definition = "fdmprinter";  // <definitions_dir>/<definition>.def.json
  double filament_diameter_mm = 1.75;
  std::string program = "CuraEngine";
};
// Errors: the pattern Cura lacks (kUnsupported).
Result<SliceJob> cura_engine_job(const Plate& plate, const CuraJobOptions& options);

}  // namespace rolypoly::slicer
