#pragma once
// A folder that is the design (README "Designing a toy", output folder): before a design is
// written into a folder, the files an earlier design wrote there are removed, and only
// those: the ones its design.json lists as rolypoly's ("files"), or, for a design.json
// written before that list, the names rolypoly always writes. Other files stay.

#include <filesystem>
#include <vector>

#include "core/result.h"

namespace rolypoly::record {

// The earlier design's files, relative to `folder`, that exist; none when the folder has no
// design.json or its design.json is not rolypoly's. Names that leave the folder (absolute,
// "..") are never returned.
std::vector<std::filesystem::path> previous_design_files(const std::filesystem::path& folder);

// Removes previous_design_files (regular files only), and the regions folder if it is then
// empty. Errors: kIo naming the file that could not be removed.
Status remove_previous_design(const std::filesystem::path& folder);

}  // namespace rolypoly::record
