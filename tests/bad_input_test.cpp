// The bad-input corpus of tests/data/bad/ (made by its make_bad.py): every file
// gives its exact error code, and every error names the file and the place in it.

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "gcode/measure.h"
#include "mesh/mesh_reader.h"
#include "print_model/profiles.h"
#include "threemf/zip_archive.h"

namespace rolypoly {
namespace {

namespace fs = std::filesystem;
const fs::path kBadDir = fs::path(ROLYPOLY_TEST_DATA_DIR) / "bad";

// Where a defect is: at a place in the file ("x.obj:12", "x.stl: byte 84",
// "x.3mf: 3D/3dmodel.model: line 5"), or the file as a whole (empty, not a zip, no
// triangles at all), when `where` is the file alone.
enum class Place { kInFile, kWholeFile };

// Every file that is refused as a whole; all others must name a place in the file.
bool is_whole_file_defect(std::string_view file) {
  for (std::string_view f :
       {"empty.stl", "empty.obj", "empty.3mf", "no_triangles.off", "not_a_zip.3mf",
        "path_climbs_out.3mf", "path_absolute.3mf", "no_moves.gcode"}) {
    if (f == file) return true;
  }
  return false;
}

void expect_placed(const Error& error, std::string_view file) {
  const std::size_t at = error.where.find(file);
  ASSERT_NE(at, std::string::npos) << error.describe();
  const Place place = is_whole_file_defect(file) ? Place::kWholeFile : Place::kInFile;
  if (place == Place::kInFile) {
    EXPECT_GT(error.where.size(), at + file.size() + 1)
        << "no place after the file: " << error.describe();
  } else {
    EXPECT_EQ(error.where.size(), at + file.size()) << error.describe();
  }
  EXPECT_FALSE(error.message.empty()) << error.describe();
}

void expect_mesh_error(std::string_view file, ErrorCode code) {
  SCOPED_TRACE(std::string(file));
  auto result = mesh::read_mesh(kBadDir / file);
  ASSERT_FALSE(result.ok()) << file << " was read: " << result->triangles.size() << " triangles";
  EXPECT_EQ(to_string(result.error().code), std::string(to_string(code)))
      << result.error().describe();
  expect_placed(result.error(), file);
}

void expect_gcode_error(std::string_view file, ErrorCode code) {
  SCOPED_TRACE(std::string(file));
  auto result = gcode::measure_gcode(kBadDir / file);
  ASSERT_FALSE(result.ok()) << file << " was measured";
  EXPECT_EQ(to_string(result.error().code), std::string(to_string(code)))
      << result.error().describe();
  expect_placed(result.error(), file);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(BadInput, EmptyFilesAreParseErrors) {
  expect_mesh_error("empty.stl", ErrorCode::kParse);
  expect_mesh_error("empty.obj", ErrorCode::kParse);
  expect_mesh_error("empty.3mf", ErrorCode::kParse);
}

TEST(BadInput, TruncatedFilesAreParseErrors) {
  expect_mesh_error("truncated_binary.stl", ErrorCode::kParse);
  expect_mesh_error("truncated_ascii.stl", ErrorCode::kParse);
  expect_mesh_error("truncated_binary.ply", ErrorCode::kParse);
}

TEST(BadInput, LyingCountsAreRefused) {
  expect_mesh_error("lying_count_binary.stl", ErrorCode::kLimit);
  expect_mesh_error("lying_counts.off", ErrorCode::kParse);
}

TEST(BadInput, EnormousCountsHitTheLimitsBeforeAllocating) {
  expect_mesh_error("enormous_counts.off", ErrorCode::kLimit);
  expect_mesh_error("enormous_count.ply", ErrorCode::kLimit);
}

// Binary after a "solid" header is read as binary STL: its count (bytes 80-83) is refused.
TEST(BadInput, BinaryAfterAnAsciiHeaderIsReadAsBinaryAndItsCountRefused) {
  expect_mesh_error("binary_as_ascii.stl", ErrorCode::kLimit);
}

TEST(BadInput, NonFiniteCoordinatesAreParseErrors) {
  expect_mesh_error("nan_coordinate.stl", ErrorCode::kParse);
  expect_mesh_error("inf_coordinate.obj", ErrorCode::kParse);
  expect_mesh_error("nan_coordinate.ply", ErrorCode::kParse);
  expect_mesh_error("nan_vertex.3mf", ErrorCode::kParse);
}

TEST(BadInput, OutOfRangeIndexIsAParseError) {
  expect_mesh_error("index_out_of_range.obj", ErrorCode::kParse);
}

TEST(BadInput, NoTrianglesIsAnInvalidMesh) {
  expect_mesh_error("no_triangles.off", ErrorCode::kInvalidMesh);
}

TEST(BadInput, OverLongObjLineHitsTheLineLimit) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n# " + std::string(70000, 'x') + "\nf 1 2 3\n";
  auto result = mesh::read_mesh_from_memory(obj, "obj", "long_line.obj");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(to_string(result.error().code), std::string(to_string(ErrorCode::kLimit)));
  expect_placed(result.error(), "long_line.obj");
}

TEST(BadInput, ThreeMfThatIsNoZipIsAParseError) {
  expect_mesh_error("not_a_zip.3mf", ErrorCode::kParse);
  expect_mesh_error("bad_xml.3mf", ErrorCode::kParse);
}

TEST(BadInput, ThreeMfZipBombIsStoppedAtTheRatioLimit) {
  expect_mesh_error("zip_bomb.3mf", ErrorCode::kLimit);
}

TEST(BadInput, ThreeMfPathTricksAreRefused) {
  expect_mesh_error("path_climbs_out.3mf", ErrorCode::kParse);
  expect_mesh_error("path_absolute.3mf", ErrorCode::kParse);
}

TEST(BadInput, ThreeMfComponentCycleIsAParseError) {
  expect_mesh_error("component_cycle.3mf", ErrorCode::kParse);
}

TEST(BadInput, ThreeMfComponentsNestedTooDeepHitTheNestingLimit) {
  expect_mesh_error("components_too_deep.3mf", ErrorCode::kLimit);
}

// A bomb made here, far beyond the shipped one: 64 MiB of one byte in a tiny archive.
TEST(BadInput, ZipBombMadeInMemoryIsStoppedWithoutInflatingIt) {
  auto zip = threemf::build_zip({{"3D/3dmodel.model", std::string(64u << 20, ' ')}}, 9);
  ASSERT_TRUE(zip.ok());
  EXPECT_LT(zip->size(), 200u * 1024);
  auto result = mesh::read_mesh_from_memory(*zip, "3mf", "bomb.3mf");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(to_string(result.error().code), std::string(to_string(ErrorCode::kLimit)))
      << result.error().describe();
  expect_placed(result.error(), "bomb.3mf");
}

TEST(BadInput, GcodeWithAbsurdNumbersIsRefused) {
  expect_gcode_error("absurd_numbers.gcode", ErrorCode::kParse);
  expect_gcode_error("absurd_coordinate.gcode", ErrorCode::kParse);
  expect_gcode_error("garbage.gcode", ErrorCode::kParse);
  expect_gcode_error("no_moves.gcode", ErrorCode::kParse);
}

TEST(BadInput, OverLongGcodeLineHitsTheLineLimit) {
  const std::string gcode = "M83\nG1 X" + std::string(2u << 20, '1') + "\n";
  auto result = gcode::measure_gcode_text(gcode, {}, "long_line.gcode");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(to_string(result.error().code), std::string(to_string(ErrorCode::kLimit)));
  expect_placed(result.error(), "long_line.gcode");
}

TEST(BadInput, BrokenProfilesAreParseErrors) {
  for (const char* file : {"truncated_material.json", "negative_density.json"}) {
    SCOPED_TRACE(file);
    auto result = print_model::parse_material(read_text(kBadDir / file), file);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(to_string(result.error().code), std::string(to_string(ErrorCode::kParse)));
    EXPECT_NE(result.error().where.find(file), std::string::npos) << result.error().describe();
  }
}

}  // namespace
}  // namespace rolypoly
