#include "threemf/threemf_writer.h"

#include "core/atomic_file.h"
#include "threemf/package_writer.h"

namespace rolypoly::threemf {
namespace {

Model core_model(const std::vector<BuildObject>& objects) {
  Model model;
  for (const BuildObject& o : objects) model.objects.push_back({o.name, {{o.name, &o.mesh}}, {}});
  return model;
}

}  // namespace

Result<std::string> model_xml(const std::vector<BuildObject>& objects) {
  return model_part_xml(core_model(objects));
}

Result<std::string> threemf_bytes(const std::vector<BuildObject>& objects) {
  Result<std::string> model = model_xml(objects);
  if (!model) return model.error();
  return package_bytes(std::move(*model));
}

Status write_3mf(const std::vector<BuildObject>& objects, const std::filesystem::path& path) {
  Result<std::string> bytes = threemf_bytes(objects);
  if (!bytes) {
    Error error = bytes.error();
    error.where = path.string();
    return error;
  }
  return write_file_atomically(path, *bytes);
}

}  // namespace rolypoly::threemf
