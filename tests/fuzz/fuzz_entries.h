#pragma once
// The entry points shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp) and the normal
// test suite (tests/fuzz_regressions_test.cpp): each feeds untrusted bytes to one reader
// and checks what comes back. A reader may refuse the bytes with an error; it must never
// crash, and what it accepts must be well-formed. Each returns "" when all is well, or
// the broken invariant, so that a fuzzer aborts on it and a test reports it.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gcode/gcode_line.h"
#include "gcode/measure.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"
#include "print_model/profiles.h"
#include "printer/protocol.h"
#include "printer/reply.h"
#include "record/design_record.h"
#include "threemf/threemf_reader.h"
#include "verify/verify.h"

namespace rolypoly::fuzz {

// Smaller than the defaults, so that a fuzzer's memory limit is not what stops it; every
// limit is still exercised, only lower.
inline mesh::ReadLimits fuzz_read_limits() {
  mesh::ReadLimits limits;
  limits.max_file_bytes = 1u << 24;
  limits.max_triangles = 200'000;
  limits.max_vertices = 200'000;
  limits.max_line_bytes = 1 << 12;
  return limits;
}

inline bool error_is_placed(const Error& error) {
  return !error.message.empty() && !error.where.empty();
}

inline std::string check_mesh(const mesh::TriangleMesh& m, const mesh::ReadLimits& limits) {
  if (m.triangles.empty()) return "an accepted mesh has no triangles";
  if (m.triangles.size() > limits.max_triangles) return "more triangles than max_triangles";
  if (m.vertices.size() > limits.max_vertices && m.vertices.size() > 3 * limits.max_triangles)
    return "more vertices than the limits allow";
  for (const auto& v : m.vertices) {
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z()))
      return "an accepted mesh has a non-finite coordinate";
  }
  for (const auto& t : m.triangles) {
    for (std::uint32_t i : t) {
      if (i >= m.vertices.size()) return "an accepted mesh has an out-of-range index";
    }
  }
  return {};
}

// `format` as for read_mesh_from_memory.
inline std::string run_mesh(std::string_view bytes, std::string_view format) {
  const mesh::ReadLimits limits = fuzz_read_limits();
  auto result = mesh::read_mesh_from_memory(bytes, format, "fuzz", limits);
  if (!result) return error_is_placed(result.error()) ? "" : "an error without message or place";
  return check_mesh(*result, limits);
}

// The 3MF model XML without the zip around it (threemf::read_3mf_model_xml), so that the
// fuzzer's mutations reach the XML reading instead of dying in the deflate stream.
inline std::string run_threemf_xml(std::string_view xml) {
  const mesh::ReadLimits limits = fuzz_read_limits();
  auto result = threemf::read_3mf_model_xml(xml, "fuzz.3mf", limits);
  if (!result) return error_is_placed(result.error()) ? "" : "an error without message or place";
  std::size_t triangles = 0;
  for (const threemf::BuildObject& object : *result) {
    if (object.name.empty()) return "a build object without a name";
    triangles += object.mesh.triangles.size();
    for (const auto& v : object.mesh.vertices) {
      if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z()))
        return "an accepted object has a non-finite coordinate";
    }
    for (const auto& t : object.mesh.triangles) {
      for (std::uint32_t i : t) {
        if (i >= object.mesh.vertices.size()) return "an accepted object has an out-of-range index";
      }
    }
  }
  if (triangles == 0) return "an accepted build has no triangles";
  if (triangles > limits.max_triangles) return "more triangles than max_triangles";
  return {};
}

// design.json as every command reads it (record::parse_design_record): what it accepts must
// hold what verify relies on (a positive density, base and grid, cells on the grid), and
// written back and read again it must be the same record.
inline std::string run_design_record(std::string_view json) {
  auto result = record::parse_design_record(json, "fuzz.json");
  if (!result) return error_is_placed(result.error()) ? "" : "an error without message or place";
  const record::DesignRecord& r = *result;
  if (!(r.settings.material.density_g_cm3 > 0) || !(r.base.shape.a_per_mm > 0) ||
      !(r.base.shape.radius_mm > 0) || !(r.grid.cell_mm > 0) || r.grid.nx <= 0 || r.grid.ny <= 0 ||
      r.grid.nz <= 0)
    return "an accepted record with a non-positive density, base or grid";
  const long long cells = static_cast<long long>(r.grid.size());
  for (const record::RegionRecord& region : r.regions) {
    for (int c : region.cells) {
      if (c < 0 || c >= cells) return "an accepted region cell off the grid";
    }
  }
  if (r.plate) (void)verify::base_plate_box(r, r.plate->base.toy_to_plate);
  auto again = record::parse_design_record(record::to_json(r).dump(), "again.json");
  if (!again) return "a record written back is refused: " + again.error().message;
  if (record::design_hash(*again) != record::design_hash(r))
    return "a record changes on a round trip";
  return {};
}

// Reads (format from the content) and validates; self-intersections only on small soups,
// so that the fuzzer spends its time on the parsers and the topology.
inline std::string run_mesh_validate(std::string_view bytes) {
  mesh::ReadLimits limits = fuzz_read_limits();
  limits.max_triangles = 20'000;
  limits.max_vertices = 60'000;
  auto result = mesh::read_mesh_from_memory(bytes, "", "fuzz", limits);
  if (!result) return {};
  if (std::string broken = check_mesh(*result, limits); !broken.empty()) return broken;
  const std::size_t input = result->triangles.size();
  mesh::ValidationOptions options;
  options.check_self_intersections = input <= 2000;
  const mesh::ValidatedMesh v = mesh::validate_and_repair(std::move(*result), options);
  if (v.report.input_triangles != input) return "report counts other input triangles";
  if (v.mesh.triangles.size() != v.report.output_triangles) return "output count mismatch";
  for (const auto& t : v.mesh.triangles) {
    for (std::uint32_t i : t) {
      if (i >= v.mesh.vertices.size()) return "validation output has an out-of-range index";
    }
  }
  if (v.report.is_solid && v.mesh.triangles.empty()) return "an empty mesh called solid";
  if (!v.report.is_solid && v.report.reason.empty()) return "not solid without a reason";
  return {};
}

inline std::string run_profiles(std::string_view json) {
  std::string broken;
  auto check = [&](const auto& result) {
    if (!result && !error_is_placed(result.error())) broken = "a profile error without place";
  };
  check(print_model::parse_material(json, "fuzz.json"));
  check(print_model::parse_printer(json, "fuzz.json"));
  check(print_model::parse_print(json, "fuzz.json"));
  auto density = print_model::parse_density(json, "fuzz.json");
  check(density);
  if (density) {
    // A profile that parses must answer for any query.
    for (double nominal : {-10.0, 0.0, 15.0, 100.0, 1e9}) {
      const double f = density->fraction_for_nominal(nominal);
      if (std::isnan(f)) return "fraction_for_nominal gave NaN";
      (void)density->nominal_for_fraction(f);
    }
  }
  return broken;
}

inline bool within(std::string_view part, std::string_view whole) {
  if (part.empty()) return true;
  return part.data() >= whole.data() && part.data() + part.size() <= whole.data() + whole.size();
}

inline std::string run_gcode_line(std::string_view text) {
  const gcode::GcodeLine line = gcode::parse_gcode_line(text);
  if (!within(line.comment, text) || !within(line.text, text) || !within(line.name, text))
    return "a view outside the line";
  if (line.kind == gcode::LineKind::kError) {
    if (line.error == nullptr) return "kError without message";
    if (line.error_column == 0 || line.error_column > text.size() + 1)
      return "error column outside the line";
  }
  for (int i = 0; i < 26; ++i) {
    if (((line.numeric >> i) & 1u) && !std::isfinite(line.values[i]))
      return "a non-finite parameter value";
  }
  return {};
}

// The first byte chooses the options (filament diameter given or not, bead offset, regions);
// the rest is the file.
inline std::string run_gcode_file(std::string_view bytes) {
  gcode::ReadOptions options;
  options.max_line_bytes = 1 << 14;
  options.max_labels = 1000;
  options.max_regions = 64;
  if (!bytes.empty()) {
    const auto flags = static_cast<unsigned char>(bytes[0]);
    if (flags & 1u) options.filament_diameter_mm = 1.75;
    options.bead_below_nozzle = (flags & 2u) != 0;
    if (flags & 4u) {
      options.region_of = gcode::box_classifier(
          {{Vec3(-10, -10, -1), Vec3(100, 100, 50), 0}, {Vec3(0, 0, 0), Vec3(1e3, 1e3, 1e3), 1}});
    }
    bytes.remove_prefix(1);
  }
  auto result = gcode::measure_gcode_text(bytes, options, "fuzz.gcode");
  if (!result) return error_is_placed(result.error()) ? "" : "a G-code error without place";
  if (result->by_region.size() > options.max_regions) return "more regions than max_regions";
  return {};
}

inline std::string run_printer_reply(std::string_view line) {
  const printer::Reply reply = printer::parse_reply(line);
  if (!within(reply.text, line) || !within(reply.name, line)) return "a view outside the line";
  (void)printer::parse_temperatures(line);
  return {};
}

// The protocol engine against a printer that says anything. Each step takes a control
// byte: low two bits pick receive (the next n bytes), tick (time passes), or a host action
// (start a job, pause, resume, cancel, a command, reconnect).
inline std::string run_protocol(std::string_view bytes) {
  printer::ProtocolConfig config;
  if (!bytes.empty()) {
    const auto flags = static_cast<unsigned char>(bytes[0]);
    config.flow = static_cast<printer::FlowMode>(flags % 3);
    config.resend_sends_ok = (flags & 4u) != 0;
    config.asks_resend = (flags & 8u) != 0;
    config.detect_firmware = (flags & 16u) != 0;
    config.command_buffer = 1 + (flags >> 5);
    bytes.remove_prefix(1);
  }
  printer::Protocol p(config);
  printer::TimeMs now = 0;
  p.connect(now);
  std::size_t out_bytes = 0;
  auto drain = [&] {
    out_bytes += p.take_output().size();
    (void)p.take_events();
  };
  drain();
  const std::vector<std::string> job = {"G28",  "M109 S200",   "G1 X10 Y10 F3000",
                                        "M105", "G1 X20 E1.5", "M400"};
  std::size_t i = 0;
  while (i < bytes.size()) {
    const auto c = static_cast<unsigned char>(bytes[i++]);
    const unsigned arg = c >> 2;
    switch (c & 3u) {
      case 0:
      case 1: {
        const std::size_t n = std::min<std::size_t>(arg + 1, bytes.size() - i);
        p.receive(bytes.substr(i, n), now);
        i += n;
        break;
      }
      case 2:
        now += static_cast<printer::TimeMs>(arg) * 700;
        p.tick(now);
        break;
      case 3:
        switch (arg % 8) {
          case 0:
            if (p.state() == printer::ProtocolState::kReady) (void)p.start_job(job, now);
            break;
          case 1:
            p.pause();
            break;
          case 2:
            p.resume(now);
            break;
          case 3:
            p.cancel(now);
            break;
          case 4:
            p.send_command("M105", now);
            break;
          case 5:
            p.connect(now);
            break;
          case 6:
            p.receive("ok\n", now);
            break;
          default:
            p.receive("FIRMWARE_NAME:Marlin 2.1.2 Cap:AUTOREPORT_TEMP:1\nok\n", now);
            break;
        }
        break;
    }
    drain();
    if (p.job_acked() < 0 || p.job_acked() > p.job_size()) return "job_acked outside the job";
    if (out_bytes > (std::size_t{1} << 26)) return "the engine sends without bound";
  }
  (void)p.next_deadline();
  return {};
}

}  // namespace rolypoly::fuzz
