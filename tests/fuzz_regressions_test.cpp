// Runs every seed of tests/fuzz/corpus/<target>/ and every crash input kept in
// tests/fuzz/regressions/<target>/ through the fuzz targets' own entry points
// (tests/fuzz/fuzz_entries.h), so that the normal suite, with or without sanitizers,
// keeps each reader answering garbage with an error or a well-formed result.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/fuzz_entries.h"

namespace rolypoly::fuzz {
namespace {

namespace fs = std::filesystem;
using Entry = std::function<std::string(std::string_view)>;

const std::vector<std::pair<std::string, Entry>>& targets() {
  static const std::vector<std::pair<std::string, Entry>> kTargets = {
      {"stl", [](std::string_view b) { return run_mesh(b, "stl"); }},
      {"obj", [](std::string_view b) { return run_mesh(b, "obj"); }},
      {"off", [](std::string_view b) { return run_mesh(b, "off"); }},
      {"ply", [](std::string_view b) { return run_mesh(b, "ply"); }},
      {"3mf", [](std::string_view b) { return run_mesh(b, "3mf"); }},
      {"mesh_validate", run_mesh_validate},
      {"profiles", run_profiles},
      {"gcode_line", run_gcode_line},
      {"gcode_file", run_gcode_file},
      {"printer_reply", run_printer_reply},
      {"protocol", run_protocol},
      {"3mf_xml", run_threemf_xml},
      {"design_record", run_design_record},
  };
  return kTargets;
}

const fs::path kFuzzDir = fs::path(ROLYPOLY_SOURCE_DIR) / "tests" / "fuzz";

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename().string().front() != '.' &&
        e.path().filename() != "README.md") {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Every input of one target, seeds and kept crashes, through its entry point.
void run_all(const std::string& target, const Entry& entry) {
  for (const char* kind : {"corpus", "regressions"}) {
    for (const fs::path& file : files_in(kFuzzDir / kind / target)) {
      SCOPED_TRACE(file.string());
      const std::string bytes = read_bytes(file);
      EXPECT_EQ(entry(bytes), "") << file;
      // Every prefix of a small seed too: truncation is the commonest damage.
      if (bytes.size() <= 2048 && std::string_view(kind) == "corpus") {
        for (std::size_t n = 0; n < bytes.size(); n += 1 + bytes.size() / 64) {
          EXPECT_EQ(entry(std::string_view(bytes).substr(0, n)), "") << file << " cut at " << n;
        }
      }
    }
  }
}

TEST(FuzzRegression, EveryTargetHasSeeds) {
  for (const auto& [target, entry] : targets()) {
    EXPECT_FALSE(files_in(kFuzzDir / "corpus" / target).empty()) << target;
  }
}

TEST(FuzzRegression, StlInputsAreAnsweredWithoutCrash) { run_all("stl", targets()[0].second); }
TEST(FuzzRegression, ObjInputsAreAnsweredWithoutCrash) { run_all("obj", targets()[1].second); }
TEST(FuzzRegression, OffInputsAreAnsweredWithoutCrash) { run_all("off", targets()[2].second); }
TEST(FuzzRegression, PlyInputsAreAnsweredWithoutCrash) { run_all("ply", targets()[3].second); }
TEST(FuzzRegression, ThreeMfInputsAreAnsweredWithoutCrash) { run_all("3mf", targets()[4].second); }
TEST(FuzzRegression, ValidationOfAnyReadMeshIsAReport) {
  run_all("mesh_validate", targets()[5].second);
}
TEST(FuzzRegression, ProfileInputsAreAnsweredWithoutCrash) {
  run_all("profiles", targets()[6].second);
}
TEST(FuzzRegression, GcodeLinesAreAnsweredWithoutCrash) {
  run_all("gcode_line", targets()[7].second);
}
TEST(FuzzRegression, GcodeFilesAreAnsweredWithoutCrash) {
  run_all("gcode_file", targets()[8].second);
}
TEST(FuzzRegression, PrinterRepliesAreAnsweredWithoutCrash) {
  run_all("printer_reply", targets()[9].second);
}
TEST(FuzzRegression, ProtocolSurvivesAnyPrinter) { run_all("protocol", targets()[10].second); }
TEST(FuzzRegression, ThreeMfModelXmlIsAnsweredWithoutCrash) {
  run_all("3mf_xml", targets()[11].second);
}
TEST(FuzzRegression, DesignRecordsAreAnsweredWithoutCrash) {
  run_all("design_record", targets()[12].second);
}

}  // namespace
}  // namespace rolypoly::fuzz
