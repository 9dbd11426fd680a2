// rolypoly verify toy.gcode [--design DIR/design.json]: what the sliced toy really is —
// mass, centre of mass and inertia of U and L from the extrusion, registered to the
// design's frame, sparse infill per design region against the design, and the verdict.

#include <fmt/core.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/terminal.h"
#include "record/design_record.h"
#include "verify/verify.h"

namespace rolypoly::cli {
namespace {

using nlohmann::ordered_json;

struct VerifyArgs {
  std::string gcode_path;
  std::string design_path;
  std::optional<double> filament_diameter_mm;
  bool json = false;
  bool quiet = false;
};

ordered_json vec_json(const Vec3& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }
ordered_json mat_json(const Mat3& m) {
  ordered_json rows = ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}
ordered_json mass_json(const mass::MassProperties& p) {
  return {{"volume_mm3", p.volume_mm3},
          {"mass_g", p.mass_g},
          {"center_of_mass_mm", vec_json(p.center_of_mass_mm)},
          {"inertia_g_mm2", mat_json(p.inertia_g_mm2)}};
}

std::filesystem::path design_file(const VerifyArgs& args) {
  if (!args.design_path.empty()) {
    std::filesystem::path p = args.design_path;
    if (std::filesystem::is_directory(p)) p /= "design.json";
    return p;
  }
  return std::filesystem::path(args.gcode_path).parent_path() / "design.json";
}

void print_part(const char* name, const verify::PartMeasure& part, double designed_mass_g,
                const Vec3& designed_com) {
  const auto& m = part.mass;
  fmt::print("  {:<5} {:>10.1f} mm³ {:>8.3f} g (designed {:.3f} g, {:+.1f} %)\n", name,
             m.volume_mm3, m.mass_g, designed_mass_g,
             designed_mass_g > 0 ? 100.0 * (m.mass_g / designed_mass_g - 1.0) : 0.0);
  fmt::print(
      "        centre of mass ({:.2f}, {:.2f}, {:.2f}) mm (designed ({:.2f}, {:.2f}, {:.2f}))\n",
      m.center_of_mass_mm.x(), m.center_of_mass_mm.y(), m.center_of_mass_mm.z(), designed_com.x(),
      designed_com.y(), designed_com.z());
  fmt::print(
      "        inertia about it (g·mm²): [{:.1f} {:.1f} {:.1f}; {:.1f} {:.1f} {:.1f}; {:.1f} "
      "{:.1f} {:.1f}]\n",
      m.inertia_g_mm2(0, 0), m.inertia_g_mm2(0, 1), m.inertia_g_mm2(0, 2), m.inertia_g_mm2(1, 0),
      m.inertia_g_mm2(1, 1), m.inertia_g_mm2(1, 2), m.inertia_g_mm2(2, 0), m.inertia_g_mm2(2, 1),
      m.inertia_g_mm2(2, 2));
}

void run(const VerifyArgs& args, CommandContext& context) {
  Terminal terminal(detect_terminal(args.quiet));
  const std::filesystem::path dpath = design_file(args);
  auto design = record::read_design_record(dpath);
  if (!design) {
    terminal.error(design.error(), "give --design DIR/design.json as written by rolypoly design");
    context.exit_code = kExitInput;
    return;
  }
  gcode::ReadOptions options;
  options.filament_diameter_mm = args.filament_diameter_mm;
  options.bead_below_nozzle = true;
  auto report = verify::verify_print(args.gcode_path, *design, options, terminal.progress());
  terminal.finish_progress();
  if (!report) {
    const Error& e = report.error();
    terminal.error(e, e.code == ErrorCode::kInvalidArgument && !args.filament_diameter_mm
                          ? "for Cura's G-code give --filament-diameter (2.85 or 1.75)"
                          : "give the G-code sliced from this design's toy.3mf");
    context.exit_code = e.code == ErrorCode::kInvalidArgument ? kExitInput : exit_code_for(e.code);
    if (context.exit_code == kExitOk) context.exit_code = kExitInput;
    return;
  }
  for (const std::string& w : report->extrusion.warnings) terminal.warning(w);
  const verify::VerifyReport& r = *report;
  const design::ToyCheck& c = r.check;
  const design::ToyCheck& designed = design->result.check;
  const record::PartMass base_plastic = record::base_plastic(*design);
  const double designed_total = designed.upper.mass_g + designed.base.mass_g;
  if (args.json) {
    ordered_json j;
    j["gcode"] = args.gcode_path;
    j["design"] = dpath.string();
    j["slicer"] = r.extrusion.slicer;
    j["filament_diameter_mm"] = r.extrusion.filament_diameter_mm;
    j["registration"] = r.registration;
    j["frame"] = "toy: z up, floor z = 0, base vertex at the origin, mm";
    j["upper"] = mass_json(r.upper.mass);
    j["upper"]["designed_mass_g"] = designed.upper.mass_g;
    j["upper"]["designed_center_of_mass_mm"] = vec_json(designed.upper.center_of_mass_mm);
    j["base"] = mass_json(r.base.mass);
    // L's plastic: a weight in its pocket is not in the G-code.
    j["base"]["designed_mass_g"] = base_plastic.mass_g;
    j["base"]["designed_center_of_mass_mm"] = vec_json(base_plastic.center_of_mass_mm);
    j["toy"] = mass_json(c.whole);
    j["toy"]["designed_mass_g"] = designed_total;
    j["toy"]["designed_center_of_mass_mm"] = vec_json(designed.whole.center_of_mass_mm);
    j["excluded"] = {{"volume_mm3", r.extrusion.excluded_total.volume.zeroth},
                     {"mass_g", r.extrusion.excluded_total.volume.zeroth *
                                    design->settings.material.density_g_cm3 / 1000.0}};
    ordered_json classes = ordered_json::object();
    for (std::size_t k = 0; k < gcode::kFeatureClassCount; ++k) {
      const auto cls = static_cast<gcode::FeatureClass>(k);
      if (gcode::is_model(cls) || r.extrusion.by_class[k].moves == 0) continue;
      classes[std::string(gcode::to_string(cls))] = r.extrusion.by_class[k].volume.zeroth;
    }
    j["excluded"]["by_class_mm3"] = classes;
    ordered_json regions = ordered_json::array();
    for (const verify::RegionCheck& rc : r.regions)
      regions.push_back({{"nominal_infill_percent", rc.nominal_percent},
                         {"predicted_sparse_mm3", rc.predicted_mm3},
                         {"deposited_sparse_mm3", rc.deposited_mm3},
                         {"ratio", rc.ratio()}});
    j["regions"] = regions;
    j["regions_note"] = "sparse infill only: the design does not share the shell out among regions";
    j["upper_sparse_outside_regions_mm3"] = r.upper_sparse_outside_regions_mm3;
    j["verdict"] = {{"balance", design::to_string(c.balance)},
                    {"rights_itself", c.rights_itself()},
                    {"righting_height_mm", c.righting_height_mm},
                    {"margin_mm", c.margin_mm},
                    {"margin_ratio", c.margin_ratio},
                    {"off_axis_mm", c.off_axis_mm},
                    {"lean_deg", c.lean_deg},
                    {"swing_amplitude_deg", c.amplitude_deg}};
    j["notes"] = r.notes;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("rolypoly verify: {}\n", args.gcode_path);
    fmt::print("  slicer {}, filament {:.2f} mm; registered by {}\n",
               r.extrusion.slicer.empty() ? "unknown" : r.extrusion.slicer,
               r.extrusion.filament_diameter_mm, r.registration);
    print_part("U", r.upper, designed.upper.mass_g, designed.upper.center_of_mass_mm);
    print_part("L", r.base, base_plastic.mass_g, base_plastic.center_of_mass_mm);
    fmt::print(
        "  toy   {:>8.3f} g (designed {:.3f} g, {:+.1f} %), centre of mass ({:.2f}, {:.2f}, "
        "{:.2f}) mm (designed ({:.2f}, {:.2f}, {:.2f}))\n",
        c.whole.mass_g, designed_total, 100.0 * (c.whole.mass_g / designed_total - 1.0),
        c.whole.center_of_mass_mm.x(), c.whole.center_of_mass_mm.y(), c.whole.center_of_mass_mm.z(),
        designed.whole.center_of_mass_mm.x(), designed.whole.center_of_mass_mm.y(),
        designed.whole.center_of_mass_mm.z());
    fmt::print("  excluded (skirt, brim, support, purge, start code) {:.1f} mm³, {:.3f} g\n",
               r.extrusion.excluded_total.volume.zeroth,
               r.extrusion.excluded_total.volume.zeroth * design->settings.material.density_g_cm3 /
                   1000.0);
    fmt::print("  sparse infill per design region (the shell is not predicted per region):\n");
    for (const verify::RegionCheck& rc : r.regions)
      fmt::print("    {:>5.1f} %  predicted {:>9.1f} mm³  deposited {:>9.1f} mm³  ratio {:.3f}\n",
                 rc.nominal_percent, rc.predicted_mm3, rc.deposited_mm3, rc.ratio());
    fmt::print("    outside the design's cells: {:.1f} mm³\n", r.upper_sparse_outside_regions_mm3);
    fmt::print(
        "  balance righting point {:.2f} mm, margin {:.2f} mm, 2a·c_M = {:.3f}, off axis {:.3f} "
        "mm, lean {:.2f}°, amplitude {:.2f}°\n",
        c.righting_height_mm, c.margin_mm, c.margin_ratio, c.off_axis_mm, c.lean_deg,
        c.amplitude_deg);
    for (const std::string& note : r.notes) fmt::print("  note    {}\n", note);
    fmt::print("  verdict {}\n", design::to_string(c.balance));
  }
  context.exit_code = c.rights_itself() ? kExitOk : kExitNotSelfRighting;
}

}  // namespace

void add_verify_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<VerifyArgs>();
  auto* cmd = app.add_subcommand(
      "verify",
      "Check a sliced toy: mass, centre of mass and inertia of U and L from the G-code, sparse "
      "infill per design region, and whether the printed toy rights itself (exit 5 if not)");
  cmd->add_option("gcode", args->gcode_path, "G-code sliced from the design's 3MF")->required();
  cmd->add_option("--design", args->design_path,
                  "design.json or its folder (default: design.json next to the G-code)");
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "filament diameter in mm; overrides the file's (Cura: 2.85 unless told)");
  cmd->add_flag("--json", args->json, "print a JSON report on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress bar or warnings");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace rolypoly::cli
