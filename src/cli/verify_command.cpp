// rolypoly verify toy.gcode [--design DIR/design.json]: what the sliced toy really is —
// U and L found in the G-code by their outer walls, every deposit attributed to the part under
// the nozzle, mass, centre of mass and inertia of each, sparse infill per design region, and
// the verdict; a G-code that does not print the design is refused with its cause (exit 3).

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
  double max_lean_deg = design::kDefaultMaxLeanDeg;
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

ordered_json fit_json(const verify::PartFit& f) {
  return {{"translation_mm", vec_json(f.toy_to_plate.translation_mm)},
          {"yaw_deg", f.yaw_deg},
          {"yaw_observed", f.yaw_observed},
          {"outer_wall_rms_mm", f.rms_mm},
          {"outer_wall_inset_mm", f.wall_inset_mm},
          {"outer_wall_off_mesh_fraction", f.far_fraction},
          {"fit_points", f.points},
          {"object_labels", f.object_labels},
          {"moved_from_design_plate_mm", f.moved_from_guess_mm},
          {"turned_from_design_plate_deg", f.turned_from_guess_deg}};
}

ordered_json part_json(const verify::PartMeasure& part, double designed_mass_g,
                       const Vec3& designed_com) {
  ordered_json j = mass_json(part.mass);
  j["designed_mass_g"] = designed_mass_g;
  j["designed_center_of_mass_mm"] = vec_json(designed_com);
  j["placement"] = fit_json(part.fit);
  j["retracted_over_it_mm"] = part.retracted_mm;
  j["unretracted_over_it_mm"] = part.unretracted_mm;
  ordered_json labels = ordered_json::object();
  for (const auto& [label, v] : part.volume_by_object_label_mm3)
    labels[label.empty() ? "(no object label)" : label] = v;
  j["volume_by_object_label_mm3"] = labels;
  return j;
}

void run(const VerifyArgs& args, CommandContext& context) {
  Terminal terminal(detect_terminal(args.quiet));
  const std::filesystem::path dpath = design_file(args);
  auto design = verify::load_design(dpath);
  if (!design) {
    terminal.error(design.error(), "give --design DIR/design.json as written by rolypoly design");
    context.exit_code = kExitInput;
    return;
  }
  verify::VerifyOptions options;
  options.filament_diameter_mm = args.filament_diameter_mm;
  options.max_lean_deg = args.max_lean_deg;
  auto report = verify::verify_print(args.gcode_path, *design, options, terminal.progress());
  terminal.finish_progress();
  if (!report) {
    const Error& e = report.error();
    terminal.error(e, e.code == ErrorCode::kInvalidArgument
                          ? "the G-code was not judged: it must print this design"
                          : "give the G-code sliced from this design's toy.3mf");
    context.exit_code = e.code == ErrorCode::kInvalidArgument ? kExitInput : exit_code_for(e.code);
    if (context.exit_code == kExitOk) context.exit_code = kExitInput;
    return;
  }
  for (const std::string& w : report->extrusion.warnings) terminal.warning(w);
  const verify::VerifyReport& r = *report;
  const design::ToyCheck& c = r.check;
  const verify::VerdictSummary& v = r.verdict;
  const record::DesignRecord& rec = design->record;
  const design::ToyCheck& designed = rec.result.check;
  const record::PartMass base_plastic = record::base_plastic(rec);
  const double designed_total = designed.upper.mass_g + designed.base.mass_g;
  const double density_g_cm3 = rec.settings.material.density_g_cm3;
  if (args.json) {
    ordered_json j;
    j["gcode"] = args.gcode_path;
    j["design"] = dpath.string();
    j["design_hash"] = design->hash;
    j["slicer"] = r.extrusion.slicer;
    j["filament_diameter_mm"] = r.extrusion.filament_diameter_mm;
    j["filament_diameter_source"] = r.extrusion.filament_diameter_source;
    j["layer_height_mm"] = r.layer_height_mm;
    j["registration"] = r.registration;
    j["frame"] = "toy: z up, floor z = 0, base vertex at the origin, mm";
    j["upper"] = part_json(r.upper, designed.upper.mass_g, designed.upper.center_of_mass_mm);
    // L's plastic: a weight in its pocket is not in the G-code.
    j["base"] = part_json(r.base, base_plastic.mass_g, base_plastic.center_of_mass_mm);
    j["toy"] = mass_json(c.whole);
    j["toy"]["designed_mass_g"] = designed_total;
    j["toy"]["designed_center_of_mass_mm"] = vec_json(designed.whole.center_of_mass_mm);
    j["excluded"] = {{"volume_mm3", r.extrusion.excluded_total.volume.zeroth},
                     {"mass_g", r.extrusion.excluded_total.volume.zeroth * density_g_cm3 / 1000.0},
                     {"retracted_mm", r.excluded_retracted_mm}};
    ordered_json classes = ordered_json::object();
    for (std::size_t k = 0; k < gcode::kFeatureClassCount; ++k) {
      const auto cls = static_cast<gcode::FeatureClass>(k);
      if (r.extrusion.by_class[k].moves == 0) continue;
      classes[std::string(gcode::to_string(cls))] = r.extrusion.by_class[k].volume.zeroth;
    }
    j["excluded"]["by_class_mm3"] = classes;
    ordered_json features = ordered_json::object();
    for (const auto& [label, vol] : r.excluded_by_feature_mm3)
      features[label.empty() ? "(no label)" : label] = vol;
    j["excluded"]["by_feature_label_mm3"] = features;
    ordered_json regions = ordered_json::array();
    for (const verify::RegionCheck& rc : r.regions)
      regions.push_back({{"nominal_infill_percent", rc.nominal_percent},
                         {"predicted_sparse_mm3", rc.predicted_mm3},
                         {"deposited_sparse_mm3", rc.deposited_mm3},
                         {"ratio", rc.ratio()}});
    j["regions"] = regions;
    j["regions_note"] = "sparse infill only: the design does not share the shell out among regions";
    j["upper_sparse_outside_regions_mm3"] = r.upper_sparse_outside_regions_mm3;
    j["verdict"] = {{"verdict", std::string(verify::to_string(v.verdict))},
                    {"line", v.line()},
                    {"balance", design::to_string(c.balance)},
                    {"rights_itself", c.rights_itself()},
                    {"leans", v.verdict == verify::Verdict::kLeans},
                    {"righting_height_mm", c.righting_height_mm},
                    {"margin_mm", c.margin_mm},
                    {"margin_ratio", c.margin_ratio},
                    {"off_axis_mm", c.off_axis_mm},
                    {"lean_deg", c.lean_deg},
                    {"max_lean_deg", v.max_lean_deg},
                    {"swing_amplitude_deg", c.amplitude_deg}};
    j["notes"] = r.notes;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("rolypoly verify: {}\n", args.gcode_path);
    fmt::print("  slicer {}, filament {:.2f} mm ({}), {:.2f} mm layers\n",
               r.extrusion.slicer.empty() ? "unknown" : r.extrusion.slicer,
               r.extrusion.filament_diameter_mm, r.extrusion.filament_diameter_source,
               r.layer_height_mm);
    fmt::print("  found by {}\n", r.registration);
    print_part("U", r.upper, designed.upper.mass_g, designed.upper.center_of_mass_mm);
    print_part("L", r.base, base_plastic.mass_g, base_plastic.center_of_mass_mm);
    fmt::print(
        "  toy   {:>8.3f} g (designed {:.3f} g, {:+.1f} %), centre of mass ({:.3f}, {:.3f}, "
        "{:.3f}) mm (designed ({:.2f}, {:.2f}, {:.2f}))\n",
        c.whole.mass_g, designed_total, 100.0 * (c.whole.mass_g / designed_total - 1.0),
        c.whole.center_of_mass_mm.x(), c.whole.center_of_mass_mm.y(), c.whole.center_of_mass_mm.z(),
        designed.whole.center_of_mass_mm.x(), designed.whole.center_of_mass_mm.y(),
        designed.whole.center_of_mass_mm.z());
    std::string excluded;
    for (const auto& [label, vol] : r.excluded_by_feature_mm3)
      excluded += fmt::format("{}{} {:.1f} mm³", excluded.empty() ? "" : ", ",
                              label.empty() ? "(no label)" : label, vol);
    fmt::print("  excluded (on neither part) {:.1f} mm³, {:.3f} g{}{}\n",
               r.extrusion.excluded_total.volume.zeroth,
               r.extrusion.excluded_total.volume.zeroth * density_g_cm3 / 1000.0,
               excluded.empty() ? "" : ": ", excluded);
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
    fmt::print("  verdict {}\n", v.line());
  }
  if (v.verdict == verify::Verdict::kLeans)
    terminal.warning(
        fmt::format("the toy rights itself but rests leaning {:.2f}° (more than "
                    "--max-lean {:.2f}°): its centre of mass is {:.3f} mm off the axis",
                    v.lean_deg, v.max_lean_deg, v.off_axis_mm));
  context.exit_code = c.rights_itself() ? kExitOk : kExitNotSelfRighting;
}

}  // namespace

void add_verify_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<VerifyArgs>();
  auto* cmd = app.add_subcommand(
      "verify",
      "Check a sliced toy: find U and L in the G-code, attribute every deposit to the part under "
      "the nozzle, report mass, centre of mass and inertia, sparse infill per design region, and "
      "whether the printed toy rights itself (exit 5 if not); a G-code that does not print the "
      "design exits 3 with the cause");
  cmd->add_option("gcode", args->gcode_path, "G-code sliced from the design's 3MF")->required();
  cmd->add_option("--design", args->design_path,
                  "design.json or its folder (default: design.json next to the G-code)");
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "filament diameter in mm; overrides the file's (default: the G-code's; Cura's "
                  "G-code without one: 2.85)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-lean", args->max_lean_deg,
                  "rest lean in degrees above which the verdict is \"rights itself but leans\" "
                  "(a warning)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print a JSON report on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress bar or warnings");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace rolypoly::cli
