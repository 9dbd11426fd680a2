#pragma once
// Writing binary STL.

#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

// Writes `mesh` as binary STL (float32, facet normals from the vertex order, zero for
// degenerate triangles). The file is written to a temporary file in the same folder and
// renamed over `path`, so a failure never leaves a half-written file. `header` fills the
// 80-byte header (cut to fit; a header starting with "solid" is prefixed so that readers
// do not take the file for ASCII).
// Errors: kInvalidArgument for an index out of range or a coordinate that is not a
// finite float, kLimit for more than 2^32 - 1 triangles, kIo when the file cannot be
// written.
Status write_stl(const TriangleMesh& mesh, const std::filesystem::path& path,
                 std::string_view header = "rolypoly");

// The bytes write_stl writes, for callers that send them elsewhere.
Result<std::string> binary_stl_bytes(const TriangleMesh& mesh,
                                     std::string_view header = "rolypoly");

}  // namespace rolypoly::mesh
