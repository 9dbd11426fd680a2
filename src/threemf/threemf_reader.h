#pragma once
// Reading the core model of a 3MF file: every object of every build item, with the item's
// transform applied and components resolved (also across model parts of the production
// extension, `p:path`), in millimetres (the model's unit is converted: micron,
// millimeter, centimeter, inch, foot, meter). The model part is found through
// `_rels/.rels`, falling back to `3D/3dmodel.model` and then to any `.model` part.
// Mirroring transforms (negative determinant) reverse the triangles, so that the mesh
// stays oriented outwards. Only model parts are read: volumes that modify the print
// (PrusaSlicer's modifiers in Metadata/Slic3r_PE_model.config, Cura's infill and cutting
// meshes) are left out, and skipped_volumes_of_3mf says which. Materials, colours and metadata are
// ignored; a model that requires an extension which changes geometry (beam lattice, slices, secure
// content) is refused with kUnsupported.
//
// Safe for untrusted archives: entries are decompressed with size and ratio limits
// (zip_archive.h), entry names with ".." or absolute paths are refused, component
// nesting is limited in depth and in total expansions, and ReadLimits bound vertices and
// triangles. Errors are placed as "toy.3mf: 3D/3dmodel.model: line 5".

#include <filesystem>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "mesh/read_limits.h"
#include "mesh/triangle_mesh.h"
#include "threemf/build_object.h"

namespace rolypoly::threemf {

// All build items in one mesh.
Result<mesh::TriangleMesh> read_3mf(const std::filesystem::path& path,
                                    const mesh::ReadLimits& limits = {});
Result<mesh::TriangleMesh> read_3mf_from_memory(std::string_view bytes,
                                                std::string_view name_for_errors,
                                                const mesh::ReadLimits& limits = {});

// The volumes the reader leaves out of a 3MF file (build_object.h): none for a file that
// holds only model parts. Errors: those of reading the file.
Result<SkippedVolumes> skipped_volumes_of_3mf(const std::filesystem::path& path,
                                              const mesh::ReadLimits& limits = {});

// The model parts of a 3MF in memory, with what was left out.
struct ModelParts {
  std::vector<BuildObject> objects;
  SkippedVolumes skipped;
};
Result<ModelParts> read_3mf_parts(std::string_view bytes, std::string_view name_for_errors,
                                  const mesh::ReadLimits& limits = {});

// One BuildObject a build item, named after its object (or "object <id>").
Result<std::vector<BuildObject>> read_3mf_objects(std::string_view bytes,
                                                  std::string_view name_for_errors,
                                                  const mesh::ReadLimits& limits = {});

// The model XML alone, read as the part 3D/3dmodel.model of a package that holds nothing
// else (no zip, no relationships): the XML level of the reader, for fuzzing and tests.
// Build items naming another part (production extension) find none: kParse.
Result<std::vector<BuildObject>> read_3mf_model_xml(std::string_view xml,
                                                    std::string_view name_for_errors,
                                                    const mesh::ReadLimits& limits = {});

}  // namespace rolypoly::threemf
