#pragma once
// Where the CLI finds profiles/, and loading the set a design needs.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"
#include "print_model/profiles.h"

namespace rolypoly::cli {

// The profiles folder, first of: --profiles; $ROLYPOLY_PROFILES; ../share/rolypoly/profiles
// beside the executable (an install to any prefix, moved or not); the source tree's (a build
// run in place); rolypoly/profiles in each of $XDG_DATA_DIRS (default /usr/local/share,
// /usr/share); the install prefix it was configured for. `tried` lists the places looked at.
struct ProfilesFolder {
  std::filesystem::path path;  // empty when none exists
  std::vector<std::filesystem::path> tried;
};
ProfilesFolder find_profiles_folder(const std::string& flag);

// find_profiles_folder's path, or the first place tried when none exists (so that errors
// name a folder).
std::filesystem::path profiles_dir(const std::string& flag);

// kIo naming every place looked at and what to do, when no profiles folder exists.
Status check_profiles_folder(const ProfilesFolder& folder);

struct ProfileSet {
  print_model::Material material;
  print_model::PrintProfile print;
  print_model::PrinterProfile printer;
  print_model::DensityProfile density;
};

Result<ProfileSet> load_profile_set(const std::filesystem::path& dir, const std::string& material,
                                    const std::string& print, const std::string& printer,
                                    const std::string& density);

}  // namespace rolypoly::cli
