#pragma once
// Where the CLI finds profiles/, and loading the set a design needs.

#include <filesystem>
#include <string>

#include "core/result.h"
#include "print_model/profiles.h"

namespace rolypoly::cli {

// --profiles if given, else ROLYPOLY_PROFILES, else the source tree's (a build run in
// place), else the installed share folder.
std::filesystem::path profiles_dir(const std::string& flag);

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
