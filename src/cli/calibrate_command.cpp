// rolypoly calibrate --slicer prusa-slicer|cura-engine --pattern P: measured-density
// profiles. Writes calibration cubes at nominal densities, slices them with the real
// slicer (or takes --from-gcode files, or --weighed masses), measures the sparse infill's
// real volume fraction and writes a "kind": "density" profile.

#include <fmt/core.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/terminal.h"
#include "core/atomic_file.h"
#include "gcode/measure.h"
#include "verify/calibration.h"

namespace rolypoly::cli {
namespace {

struct CalibrateArgs {
  std::string slicer = "prusa-slicer";
  std::string pattern = "gyroid";
  std::vector<double> densities{10, 15, 20, 30, 40, 50, 60, 80};
  std::vector<std::string> from_gcode;
  std::vector<double> weighed_g;
  double material_density_g_cm3 = 1.24;
  std::optional<double> filament_diameter_mm;
  std::string output;
  std::string work_dir;
  double side_mm = 30.0;
  bool quiet = false;
};

std::string quoted(const std::filesystem::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

verify::CalibrationCube cube_for(const CalibrateArgs& args) {
  verify::CalibrationCube cube;
  cube.side_mm = args.side_mm;
  cube.line_width_mm = args.slicer == "cura-engine" ? 0.4 : 0.45;
  cube.rules = layer_model::rules_for_slicer(args.slicer);
  return cube;
}

std::string slice_command(const CalibrateArgs& args, const verify::CalibrationCube& cube,
                          double density, const std::filesystem::path& stl,
                          const std::filesystem::path& gcode) {
  if (args.slicer == "prusa-slicer") {
    return fmt::format(
        "prusa-slicer --export-gcode --fill-density {}% --fill-pattern {} --perimeters {} "
        "--top-solid-layers {} --bottom-solid-layers {} --top-solid-min-thickness 0 "
        "--bottom-solid-min-thickness 0 --layer-height {} --first-layer-height {} "
        "--nozzle-diameter 0.4 --extrusion-width {} --skirts 0 -o {} {} > /dev/null 2>&1",
        density, args.pattern, cube.perimeters, cube.top_layers, cube.bottom_layers,
        cube.layer_height_mm, cube.layer_height_mm, cube.line_width_mm, quoted(gcode), quoted(stl));
  }
  const std::string defs = "/usr/share/cura/resources/definitions";
  const double w = cube.line_width_mm;
  return fmt::format(
      "CURA_ENGINE_SEARCH_PATH={0}:/usr/share/cura/resources/extruders CuraEngine slice -j "
      "{0}/fdmprinter.def.json -s layer_height={1} -s layer_height_0={1} -s line_width={2} -s "
      "wall_line_width_0={2} -s wall_line_width_x={2} -s infill_line_width={2} -s "
      "skin_line_width={2} -s wall_line_count={3} -s top_layers={4} -s bottom_layers={5} -s "
      "infill_pattern={6} -s infill_sparse_density={7} -s infill_line_distance={8} -s "
      "adhesion_type=none -s machine_width=200 -s machine_depth=200 -s mesh_position_x=100 -s "
      "mesh_position_y=100 -l {9} -o {10} > /dev/null 2>&1",
      defs, cube.layer_height_mm, w, cube.perimeters, cube.top_layers, cube.bottom_layers,
      args.pattern, density, verify::cura_line_distance_mm(args.pattern, w, density), quoted(stl),
      quoted(gcode));
}

void run(const CalibrateArgs& args, CommandContext& context) {
  Terminal terminal(detect_terminal(args.quiet));
  auto fail = [&](ErrorCode code, const std::string& message, const char* hint, int exit) {
    terminal.error(make_error(code, message), hint);
    context.exit_code = exit;
  };
  if (args.slicer != "prusa-slicer" && args.slicer != "cura-engine")
    return fail(ErrorCode::kInvalidArgument, "--slicer must be prusa-slicer or cura-engine", "",
                kExitUsage);
  if (!args.from_gcode.empty() && args.from_gcode.size() != args.densities.size())
    return fail(ErrorCode::kInvalidArgument, "give one --from-gcode file per --densities value", "",
                kExitUsage);
  if (!args.weighed_g.empty() && args.weighed_g.size() != args.densities.size())
    return fail(ErrorCode::kInvalidArgument, "give one --weighed mass (g) per --densities value",
                "", kExitUsage);
  const verify::CalibrationCube cube = cube_for(args);
  std::vector<verify::CalibrationPoint> points;
  std::filesystem::path work = args.work_dir.empty()
                                   ? std::filesystem::temp_directory_path() /
                                         fmt::format("rolypoly_calibrate_{}", ::getpid())
                                   : std::filesystem::path(args.work_dir);
  const bool slicing = args.from_gcode.empty() && args.weighed_g.empty();
  if (slicing || args.weighed_g.size() > 0) {
    std::error_code ec;
    std::filesystem::create_directories(work, ec);
    if (Status s = write_file_atomically(work / "cube.stl", verify::cube_stl(cube.side_mm)); !s) {
      terminal.error(s.error());
      context.exit_code = kExitOutput;
      return;
    }
  }
  for (std::size_t i = 0; i < args.densities.size(); ++i) {
    const double d = args.densities[i];
    if (!(d > 0 && d < 100))
      return fail(ErrorCode::kInvalidArgument, fmt::format("density {} % is outside (0, 100)", d),
                  "", kExitUsage);
    if (!args.weighed_g.empty()) {
      points.push_back(
          verify::point_from_mass(cube, d, args.weighed_g[i], args.material_density_g_cm3));
      continue;
    }
    std::filesystem::path gcode_path;
    if (!args.from_gcode.empty()) {
      gcode_path = args.from_gcode[i];
    } else {
      gcode_path = work / fmt::format("cube_{}_{}_{:g}.gcode", args.slicer, args.pattern, d);
      const std::string cmd = slice_command(args, cube, d, work / "cube.stl", gcode_path);
      if (std::system(cmd.c_str()) != 0)
        return fail(ErrorCode::kIo, fmt::format("the slicer failed: {}", cmd),
                    "check that the slicer is installed (docs/slicers.md)", kExitFailure);
    }
    gcode::ReadOptions options;
    options.filament_diameter_mm = args.filament_diameter_mm;
    if (!options.filament_diameter_mm && args.slicer == "cura-engine")
      options.filament_diameter_mm = 2.85;  // fdmprinter's material_diameter
    auto report = gcode::measure_gcode(gcode_path, options);
    if (!report) {
      terminal.error(report.error(), "give G-code of a calibration cube");
      context.exit_code = exit_code_for(report.error().code);
      return;
    }
    const double sparse =
        report->by_class[static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill)]
            .volume.zeroth;
    points.push_back(verify::point_from_sparse(cube, d, sparse));
    if (!args.quiet)
      fmt::print(stderr,
                 "  {:>5.1f} %  sparse infill {:>9.1f} mm³ of {:.1f} mm³: fraction {:.4f}\n", d,
                 sparse, cube.interior_mm3(), points.back().fraction);
  }
  const std::string name =
      fmt::format("{} {} (0.4 mm nozzle, 0.2 mm layers), measured", args.slicer, args.pattern);
  auto profile = verify::make_profile(points, args.slicer, args.pattern, name);
  if (!profile) {
    terminal.error(profile.error());
    context.exit_code = kExitUsage;
    return;
  }
  const std::string note =
      args.weighed_g.empty()
          ? fmt::format(
                "Measured by rolypoly calibrate from sliced {} mm cubes: sparse-infill volume "
                "of the G-code over the interior the infill fills (the design's shell "
                "model: {} perimeters of {} mm, {} top and {} bottom layers of {} mm).",
                cube.side_mm, cube.perimeters, cube.line_width_mm, cube.top_layers,
                cube.bottom_layers, cube.layer_height_mm)
          : "Measured by rolypoly calibrate from weighed cubes (shell taken as solid).";
  const std::string text = verify::profile_json(*profile, cube, points, note);
  const std::filesystem::path out =
      args.output.empty()
          ? std::filesystem::path(fmt::format(
                "{}_{}_0.4n_0.2l.json",
                args.slicer == "prusa-slicer" ? "prusaslicer" : "curaengine", args.pattern))
          : std::filesystem::path(args.output);
  if (Status s = write_file_atomically(out, text); !s) {
    terminal.error(s.error());
    context.exit_code = kExitOutput;
    return;
  }
  if (!args.quiet) fmt::print(stderr, "  profile written to {}\n", out.string());
  context.exit_code = kExitOk;
}

}  // namespace

void add_calibrate_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Measure a slicer's real infill volume fraction per nominal % from calibration cubes and "
      "write a measured-density profile");
  cmd->add_option("--slicer", args->slicer, "prusa-slicer or cura-engine")->capture_default_str();
  cmd->add_option("--pattern", args->pattern,
                  "infill pattern as the slicer names it (PrusaSlicer rectilinear, grid, gyroid, "
                  "cubic; Cura lines, grid, gyroid, cubic)")
      ->capture_default_str();
  cmd->add_option("--densities", args->densities, "nominal infill % values")->delimiter(',');
  cmd->add_option("--from-gcode", args->from_gcode,
                  "G-code of the cubes already sliced, one per density, in order")
      ->delimiter(',');
  cmd->add_option("--weighed", args->weighed_g, "masses (g) of printed cubes, one per density")
      ->delimiter(',');
  cmd->add_option("--material-density", args->material_density_g_cm3,
                  "g/cm³, for --weighed (PLA 1.24)")
      ->capture_default_str();
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "mm; overrides the G-code's (Cura: 2.85 unless told)");
  cmd->add_option("--side", args->side_mm, "cube side, mm")->capture_default_str();
  cmd->add_option("-o,--output", args->output,
                  "profile file (default <slicer>_<pattern>_0.4n_0.2l.json here)");
  cmd->add_option("--work-dir", args->work_dir,
                  "where the cubes and G-code go (default: a temp dir)");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress on stderr");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace rolypoly::cli
