// rolypoly gcode-stats FILE.gcode: what a sliced file really deposits, per object and
// feature, with skirt, brim, support and purge apart, and the slicer's own estimate.

#include <fmt/core.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/terminal.h"
#include "gcode/measure.h"
#include "mass/mass_properties.h"

namespace rolypoly::cli {
namespace {

struct GcodeStatsArgs {
  std::string path;
  std::optional<double> filament_diameter_mm;
  double density_g_cm3 = 1.24;
  bool json = false;
  bool quiet = false;
  bool bead_below_nozzle = false;
};

nlohmann::ordered_json vec_json(const Vec3& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

nlohmann::ordered_json mat_json(const Mat3& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}

nlohmann::ordered_json totals_json(const gcode::FeatureTotals& t, double density) {
  nlohmann::ordered_json j;
  j["volume_mm3"] = t.volume.zeroth;
  j["filament_mm"] = t.filament_mm;
  j["path_mm"] = t.path_mm;
  j["moves"] = t.moves;
  const mass::MassProperties p = mass::mass_properties(t.volume, density);
  j["mass_g"] = p.mass_g;
  if (t.volume.zeroth > 0) {
    j["center_of_mass_mm"] = vec_json(p.center_of_mass_mm);
    j["inertia_g_mm2"] = mat_json(p.inertia_g_mm2);
  } else {
    j["center_of_mass_mm"] = nullptr;
    j["inertia_g_mm2"] = nullptr;
  }
  return j;
}

std::string object_name(const std::string& object) {
  return object.empty() ? "(outside objects)" : object;
}

std::string feature_name(const std::string& feature) {
  return feature.empty() ? "(no label)" : feature;
}

std::string duration_text(double s) {
  const long total = std::lround(s);
  const long h = total / 3600, m = total / 60 % 60, sec = total % 60;
  if (h > 0) return fmt::format("{}h {:02}m {:02}s", h, m, sec);
  return fmt::format("{}m {:02}s", m, sec);
}

nlohmann::ordered_json report_json(const gcode::ExtrusionReport& r, const GcodeStatsArgs& args) {
  const double rho = args.density_g_cm3;
  nlohmann::ordered_json j;
  j["file"] = args.path;
  j["slicer"] = r.slicer;
  j["flavor"] = r.flavor;
  j["density_g_cm3"] = rho;
  j["filament_diameter_mm"] = r.filament_diameter_mm;
  j["filament_diameter_source"] = r.filament_diameter_source;
  j["volumetric_e"] = r.volumetric;
  j["bead_below_nozzle"] = args.bead_below_nozzle;
  j["lines"] = r.lines;
  j["layers"] = r.layers;
  j["moves"] = r.moves;
  j["estimated_time_s"] =
      r.estimated_time_s ? nlohmann::ordered_json(*r.estimated_time_s) : nullptr;
  j["footer_filament_mm"] =
      r.footer_filament_mm ? nlohmann::ordered_json(*r.footer_filament_mm) : nullptr;
  j["footer_filament_cm3"] =
      r.footer_filament_cm3 ? nlohmann::ordered_json(*r.footer_filament_cm3) : nullptr;
  j["model"] = totals_json(r.model_total, rho);
  if (r.model_total.moves > 0) {
    j["model"]["bounds_mm"] = {{"min", vec_json(r.model_min)}, {"max", vec_json(r.model_max)}};
  }
  j["excluded"] = totals_json(r.excluded_total, rho);
  nlohmann::ordered_json classes = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < gcode::kFeatureClassCount; ++c) {
    if (r.by_class[c].moves == 0) continue;
    classes[std::string(gcode::to_string(static_cast<gcode::FeatureClass>(c)))] =
        totals_json(r.by_class[c], rho);
  }
  j["classes"] = classes;
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (const auto& [object, features] : r.by_object_and_feature) {
    nlohmann::ordered_json o;
    o["name"] = object;
    gcode::FeatureTotals model, excluded;
    nlohmann::ordered_json fs = nlohmann::ordered_json::array();
    for (const auto& [feature, t] : features) {
      nlohmann::ordered_json f = totals_json(t, rho);
      const gcode::FeatureClass cls = gcode::classify_feature(feature);
      f["label"] = feature;
      f["class"] = std::string(gcode::to_string(cls));
      f["model"] = gcode::is_model(cls);
      fs.push_back(f);
      (gcode::is_model(cls) ? model : excluded) += t;
    }
    o["model"] = totals_json(model, rho);
    o["excluded"] = totals_json(excluded, rho);
    o["features"] = fs;
    objects.push_back(o);
  }
  j["objects"] = objects;
  const auto& n = r.non_depositing;
  j["non_depositing"] = {{"retracted_mm", n.retracted_mm},
                         {"retracts", n.retracts},
                         {"primed_mm", n.primed_mm},
                         {"primes", n.primes},
                         {"wiped_mm", n.wiped_mm},
                         {"wipes", n.wipes},
                         {"blobbed_mm", n.blobbed_mm},
                         {"blobs", n.blobs},
                         {"firmware_retracts", n.firmware_retracts},
                         {"firmware_unretracts", n.firmware_unretracts}};
  j["warnings"] = r.warnings;
  return j;
}

void print_totals_line(const char* indent, const std::string& name, const gcode::FeatureTotals& t,
                       double rho) {
  const mass::MassProperties p = mass::mass_properties(t.volume, rho);
  if (t.volume.zeroth > 0) {
    fmt::print("{}{:<28} {:>11.1f} mm³ {:>9.3f} g   centre ({:.2f}, {:.2f}, {:.2f}) mm\n", indent,
               name, t.volume.zeroth, p.mass_g, p.center_of_mass_mm.x(), p.center_of_mass_mm.y(),
               p.center_of_mass_mm.z());
  } else {
    fmt::print("{}{:<28} {:>11.1f} mm³ {:>9.3f} g\n", indent, name, 0.0, 0.0);
  }
}

void print_human(const gcode::ExtrusionReport& r, const GcodeStatsArgs& args) {
  const double rho = args.density_g_cm3;
  fmt::print("{}\n", args.path);
  fmt::print("  slicer: {}{}\n", r.slicer.empty() ? "unknown" : r.slicer,
             r.flavor.empty() ? "" : fmt::format(" (flavour {})", r.flavor));
  fmt::print("  {} lines, {} layers, {} moves; filament {:.2f} mm ({}){}; density {:.3f} g/cm³\n",
             r.lines, r.layers, r.moves, r.filament_diameter_mm,
             r.filament_diameter_source.empty() ? "not needed" : r.filament_diameter_source.c_str(),
             r.volumetric ? ", volumetric E" : "", rho);
  if (r.estimated_time_s) {
    fmt::print("  slicer's time estimate: {}\n", duration_text(*r.estimated_time_s));
  }
  fmt::print("\n");
  print_totals_line("", "model (printed part)", r.model_total, rho);
  if (r.model_total.volume.zeroth > 0) {
    const Mat3 inertia = mass::mass_properties(r.model_total.volume, rho).inertia_g_mm2;
    fmt::print("  inertia about the centre of mass (g·mm²):\n");
    for (int i = 0; i < 3; ++i) {
      fmt::print("    [{:>12.2f} {:>12.2f} {:>12.2f}]\n", inertia(i, 0), inertia(i, 1),
                 inertia(i, 2));
    }
    fmt::print("  bounds ({:.2f}, {:.2f}, {:.2f}) – ({:.2f}, {:.2f}, {:.2f}) mm\n", r.model_min.x(),
               r.model_min.y(), r.model_min.z(), r.model_max.x(), r.model_max.y(), r.model_max.z());
  }
  print_totals_line("", "excluded (not the part)", r.excluded_total, rho);
  fmt::print("\n  by class:\n");
  for (std::size_t c = 0; c < gcode::kFeatureClassCount; ++c) {
    if (r.by_class[c].moves == 0) continue;
    const auto cls = static_cast<gcode::FeatureClass>(c);
    print_totals_line(
        "    ",
        fmt::format("{}{}", gcode::to_string(cls), gcode::is_model(cls) ? "" : " (excluded)"),
        r.by_class[c], rho);
  }
  for (const auto& [object, features] : r.by_object_and_feature) {
    fmt::print("\n  object {}:\n", object_name(object));
    for (const auto& [feature, t] : features) {
      const auto cls = gcode::classify_feature(feature);
      print_totals_line("    ", feature_name(feature) + (gcode::is_model(cls) ? "" : " (excluded)"),
                        t, rho);
    }
  }
  const auto& n = r.non_depositing;
  fmt::print(
      "\n  not deposited: retracted {:.1f} mm ({}), refilled {:.1f} mm ({}), wiped {:.1f} mm "
      "({}), firmware G10/G11 {}/{}; deposited in place beyond a refill: {:.2f} mm ({})\n",
      n.retracted_mm, n.retracts, n.primed_mm, n.primes, n.wiped_mm, n.wipes, n.firmware_retracts,
      n.firmware_unretracts, n.blobbed_mm, n.blobs);
  if (r.footer_filament_mm || r.footer_filament_cm3) {
    const double deposited_mm = r.model_total.filament_mm + r.excluded_total.filament_mm;
    fmt::print("  slicer's footer:");
    if (r.footer_filament_mm) fmt::print(" {:.2f} mm of filament", *r.footer_filament_mm);
    if (r.footer_filament_cm3) fmt::print(" {:.3f} cm³", *r.footer_filament_cm3);
    fmt::print("; measured {:.2f} mm, {:.3f} cm³ deposited\n", deposited_mm,
               (r.model_total.volume.zeroth + r.excluded_total.volume.zeroth) / 1000.0);
  }
}

void run(const GcodeStatsArgs& args, CommandContext& context) {
  Terminal terminal(detect_terminal(args.quiet));
  if (!(args.density_g_cm3 > 0.0 && args.density_g_cm3 < 100.0)) {
    terminal.error(make_error(ErrorCode::kInvalidArgument, "--density must be positive (g/cm³)"));
    context.exit_code = kExitUsage;
    return;
  }
  gcode::ReadOptions options;
  options.filament_diameter_mm = args.filament_diameter_mm;
  options.bead_below_nozzle = args.bead_below_nozzle;
  auto report = gcode::measure_gcode(args.path, options, terminal.progress());
  terminal.finish_progress();
  if (!report.ok()) {
    const Error& e = report.error();
    const char* hint = e.code == ErrorCode::kParse ? "give a G-code file as written by a slicer"
                       : e.code == ErrorCode::kIo  ? "check the path and its permissions"
                                                   : "";
    terminal.error(e, hint);
    context.exit_code = exit_code_for(e.code);
    return;
  }
  for (const std::string& w : report->warnings) terminal.warning(w);
  if (args.json) {
    fmt::print("{}\n", report_json(*report, args).dump(2));
  } else {
    print_human(*report, args);
  }
  context.exit_code = kExitOk;
}

}  // namespace

void add_gcode_stats_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<GcodeStatsArgs>();
  auto* cmd = app.add_subcommand(
      "gcode-stats",
      "Measure what a sliced G-code file deposits: volume, mass, centre of mass and inertia per "
      "object and feature, skirt/brim/support/purge apart");
  cmd->add_option("file", args->path, "G-code file (PrusaSlicer, OrcaSlicer, Cura, ...)")
      ->required();
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "filament diameter in mm; overrides the file's (needed for Cura's Marlin "
                  "flavour, which does not state it)");
  cmd->add_option("--density", args->density_g_cm3, "material density in g/cm³ (PLA 1.24)")
      ->capture_default_str();
  cmd->add_flag("--bead-below-nozzle", args->bead_below_nozzle,
                "centre each layer's material half a layer below the nozzle path (where the "
                "bead really lies) instead of on it");
  cmd->add_flag("--json", args->json, "print a JSON report on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress bar or warnings");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace rolypoly::cli
