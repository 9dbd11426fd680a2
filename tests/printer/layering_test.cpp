// printer/ is its own library: of src/ it may use only the shared result type
// (core/result.h, the CMake target rolypoly_base). An include of anything else of src/ would
// tie the printer host to the mesh library; this test fails on one.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

std::vector<std::string> project_includes(const std::filesystem::path& file) {
  std::vector<std::string> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t at = line.find("#include \"");
    if (at != 0) continue;
    const std::size_t end = line.find('"', 10);
    if (end != std::string::npos) out.push_back(line.substr(10, end - 10));
  }
  return out;
}

TEST(PrinterLayering, IncludesNothingOfSrcButTheResultType) {
  const std::filesystem::path root = std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "printer";
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const auto ext = entry.path().extension();
    if (ext != ".h" && ext != ".cpp") continue;
    ++files;
    for (const std::string& inc : project_includes(entry.path())) {
      EXPECT_TRUE(inc.rfind("printer/", 0) == 0 || inc == "core/result.h")
          << entry.path().string() << " includes \"" << inc << "\"";
    }
  }
  EXPECT_GT(files, 10);
}

}  // namespace
