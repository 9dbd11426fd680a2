#pragma once
// Reading meshes from STL, OBJ, OFF, PLY and 3MF files. Safe for untrusted input: no read
// past a buffer, no unbounded allocation (see ReadLimits), no exceptions; every error names
// the file and the place ("toy.stl: byte 84", "toy.obj:12",
// "toy.3mf: 3D/3dmodel.model: line 5") and says what to do.
//
// Formats:
// - STL, binary and ASCII, told apart by content (many binary files start with "solid").
//   A binary file longer than its triangle count needs is accepted (trailing bytes are
//   ignored); a shorter one is an error. Returned unwelded: three vertices a triangle.
// - OBJ: `v` and `f` (polygons fan-triangulated, negative indices); everything else ignored.
// - OFF (also COFF, NOFF, STOFF ...; not 4OFF, nOFF or binary OFF).
// - PLY: ascii, binary_little_endian, binary_big_endian; vertex x y z of any numeric type,
//   face `vertex_indices` (or `vertex_index`) list of any integer type; other properties
//   and elements are skipped.
// - 3MF core model: see threemf/threemf_reader.h.
// Coordinates must be finite; indices must be in range; a file with no triangles is an
// error (kInvalidMesh). Units: as in the file (3MF is converted to millimetres).

#include <filesystem>
#include <string_view>

#include "core/result.h"
#include "mesh/read_limits.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

// The format comes from the extension (case-insensitive: .stl .obj .off .ply .3mf) and,
// for any other extension, from the content. A file that fails to parse as its extension
// says but whose content is plainly another format (an OBJ named .stl) is read as that.
Result<TriangleMesh> read_mesh(const std::filesystem::path& path, const ReadLimits& limits = {});

// `format` is "stl", "obj", "off", "ply" or "3mf" (case-insensitive), or "" to tell it
// from the content. `name_for_errors` is the file part of every error's `where`.
Result<TriangleMesh> read_mesh_from_memory(std::string_view bytes, std::string_view format,
                                           std::string_view name_for_errors,
                                           const ReadLimits& limits = {});

// "stl", "obj", "off", "ply", "3mf" from the content, or "" when it matches none.
std::string_view sniff_mesh_format(std::string_view bytes);

}  // namespace rolypoly::mesh
