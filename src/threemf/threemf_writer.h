#pragma once
// Writing a core-spec 3MF file (unit millimeter): one object and one build item (without
// transform) for each BuildObject. The file is built in memory, written to a temporary
// file in the same folder and renamed over `path`: a failure never leaves a half file.
// Coordinates are written in shortest round-trip form, so read_3mf gives them back
// exactly.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"
#include "threemf/build_object.h"

namespace rolypoly::threemf {

// Errors: kInvalidArgument when there are no objects, an object has no triangles, an index
// is out of range or a coordinate is not finite; kIo when the file cannot be written.
Status write_3mf(const std::vector<BuildObject>& objects, const std::filesystem::path& path);

// The bytes write_3mf writes.
Result<std::string> threemf_bytes(const std::vector<BuildObject>& objects);

// The model part (3D/3dmodel.model) of that file.
Result<std::string> model_xml(const std::vector<BuildObject>& objects);

}  // namespace rolypoly::threemf
