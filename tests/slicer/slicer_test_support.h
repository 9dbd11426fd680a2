#pragma once
// Helpers shared by the slicer tests: unpacking our 3MF files, running programs (the real
// slicers on our projects among them), and measuring G-code per region.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/write_stl.h"
#include "slicer/cura_project.h"
#include "slicer/plate.h"
#include "slicer/prusa_project.h"
#include "slicer/slice_job.h"
#include "support/run_command.h"
#include "threemf/zip_archive.h"

namespace rolypoly::slicer::test_support {

using ::rolypoly::test::have_program;

inline std::string read_text(const std::filesystem::path& p) {
  return ::rolypoly::test::read_text(p.string());
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// An entry of a zip archive in memory; "" when absent.
inline std::string zip_entry(const std::string& zip_bytes, const std::string& name) {
  auto reader = threemf::ZipReader::open(zip_bytes, "test.3mf");
  if (!reader) return {};
  auto index = reader->find(name);
  if (!index) return {};
  auto data = reader->read(*index);
  return data ? *data : std::string();
}

inline int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Slices the plate with the real slicer through our own job builders (the project or the STL
// files in `dir`, named after `name`); the G-code's path, none when the slicer failed.
inline std::optional<std::filesystem::path> slice_plate(SlicerKind kind, const Plate& plate,
                                                        const ::rolypoly::test::TempDir& dir,
                                                        const std::string& name) {
  const std::filesystem::path gcode = dir.file(name + ".gcode");
  SliceJob job;
  if (kind == SlicerKind::kPrusaSlicer) {
    write_text(dir.file(name + ".3mf"), *prusa_project_bytes(plate));
    job = prusa_slicer_job(plate, {dir.file(name + ".3mf"), gcode, std::nullopt, "prusa-slicer"});
  } else {
    CuraJobOptions o;
    o.work_dir = dir.file(name);
    o.output_gcode = gcode;
    std::filesystem::create_directories(o.work_dir);
    job = *cura_engine_job(plate, o);
    for (const StlInput& in : job.inputs)
      EXPECT_TRUE(mesh::write_stl(in.mesh, o.work_dir / in.file_name).ok());
  }
  std::vector<std::string> argv{job.program};
  argv.insert(argv.end(), job.args.begin(), job.args.end());
  std::vector<std::string> env;
  for (const auto& [k, v] : job.env) env.push_back(k + "=" + v);
  const ::rolypoly::test::CommandResult r = ::rolypoly::test::run_command(argv, env);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return std::nullopt;
  return gcode;
}

}  // namespace rolypoly::slicer::test_support
