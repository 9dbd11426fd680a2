#include "cli/profile_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <string_view>

#include <fmt/core.h>

namespace rolypoly::cli {
namespace {

std::filesystem::path executable_dir() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : self.parent_path();
}

std::vector<std::filesystem::path> xdg_data_dirs() {
  const char* env = std::getenv("XDG_DATA_DIRS");
  const std::string_view dirs =
      env != nullptr && env[0] != '\0' ? env : "/usr/local/share:/usr/share";
  std::vector<std::filesystem::path> out;
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    if (end > start) out.emplace_back(std::string(dirs.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

}  // namespace

ProfilesFolder find_profiles_folder(const std::string& flag) {
  ProfilesFolder f;
  auto candidate = [&](const std::filesystem::path& p) {
    if (!f.path.empty() || p.empty()) return;
    f.tried.push_back(p);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) f.path = p;
  };
  // What the user names is the only place looked at: a wrong --profiles is an error, not a
  // reason to take another folder.
  if (!flag.empty()) {
    candidate(flag);
    return f;
  }
  if (const char* env = std::getenv("ROLYPOLY_PROFILES"); env != nullptr && env[0] != '\0') {
    candidate(env);
    return f;
  }
  const std::filesystem::path exe = executable_dir();
  if (!exe.empty()) candidate((exe / ".." / "share" / "rolypoly" / "profiles").lexically_normal());
  candidate(ROLYPOLY_SOURCE_PROFILES_DIR);
  for (const std::filesystem::path& d : xdg_data_dirs()) candidate(d / "rolypoly" / "profiles");
  candidate(ROLYPOLY_INSTALL_PROFILES_DIR);
  return f;
}

std::filesystem::path profiles_dir(const std::string& flag) {
  const ProfilesFolder f = find_profiles_folder(flag);
  if (!f.path.empty()) return f.path;
  return f.tried.empty() ? std::filesystem::path(ROLYPOLY_INSTALL_PROFILES_DIR) : f.tried.front();
}

Status check_profiles_folder(const ProfilesFolder& f) {
  if (!f.path.empty()) return ok_status();
  std::string tried;
  for (const std::filesystem::path& p : f.tried) tried += (tried.empty() ? "" : ", ") + p.string();
  return make_error(ErrorCode::kIo,
                    fmt::format("no profiles folder found (looked in {}); give --profiles DIR or "
                                "set ROLYPOLY_PROFILES to the folder with materials/, print/, "
                                "printers/ and density/",
                                tried));
}

Result<ProfileSet> load_profile_set(const std::filesystem::path& dir, const std::string& material,
                                    const std::string& print, const std::string& printer,
                                    const std::string& density) {
  using namespace print_model;
  ProfileSet set;
  Result<std::filesystem::path> f = find_profile(dir, "materials", material);
  if (!f) return f.error();
  Result<Material> m = load_material(*f);
  if (!m) return m.error();
  set.material = *m;
  f = find_profile(dir, "print", print);
  if (!f) return f.error();
  Result<PrintProfile> p = load_print(*f);
  if (!p) return p.error();
  set.print = *p;
  f = find_profile(dir, "printers", printer);
  if (!f) return f.error();
  Result<PrinterProfile> pr = load_printer(*f);
  if (!pr) return pr.error();
  set.printer = *pr;
  f = find_profile(dir, "density", density);
  if (!f) return f.error();
  Result<DensityProfile> d = load_density(*f);
  if (!d) return d.error();
  set.density = *d;
  return set;
}

}  // namespace rolypoly::cli
