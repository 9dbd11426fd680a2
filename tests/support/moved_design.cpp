#include "support/moved_design.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "mesh/mesh_reader.h"
#include "mesh/write_stl.h"

namespace rolypoly::test {

std::string design_with_upper_moved(const std::string& folder, const std::string& into,
                                    double dx_mm) {
  namespace fs = std::filesystem;
  if (!fs::exists(into)) {
    fs::create_directories(into);
    for (const char* f : {"design.json", "base.stl"})
      fs::copy_file(folder + "/" + f, into + "/" + f);
    Result<mesh::TriangleMesh> upper = mesh::read_mesh(folder + "/upper.stl");
    EXPECT_TRUE(upper) << upper.error().describe();
    if (upper) {
      for (Vec3& v : upper->vertices) v.x() += dx_mm;
      EXPECT_TRUE(mesh::write_stl(*upper, into + "/upper.stl", "moved"));
    }
  }
  return into + "/design.json";
}

}  // namespace rolypoly::test
