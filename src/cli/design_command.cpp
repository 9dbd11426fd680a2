#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/core.h>
#include <fmt/ranges.h>

#include "analysis/toy_analysis.h"
#include "cli/commands.h"
#include "cli/design_slicer_loop.h"
#include "cli/exit_codes.h"
#include "cli/profile_paths.h"
#include "cli/terminal.h"
#include "design/base_material_choice.h"
#include "design/design_toy.h"
#include "design/orientation.h"
#include "design/upper_part.h"
#include "design/weight_pocket.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"
#include <nlohmann/json.hpp>

#include "record/make_record.h"
#include "report/toy_report.h"
#include "slicer/design_folder.h"

namespace rolypoly::cli {
namespace {

struct DesignArgs {
  std::string mesh;
  std::string output;
  std::string units = "mm";
  std::string up = "+z";
  std::optional<double> height_mm;
  std::optional<double> scale;
  std::string material = "pla";
  std::string upper_material;  // --upper-material, empty: --material
  std::string base_material;   // --base-material ID or auto, empty: --material
  std::string print = "standard_0.2mm";
  std::string printer = "prusa_mk3s";
  std::string density = "auto";
  std::string profiles;
  double min_infill = 10.0;
  std::optional<double> cut_height;
  bool no_peg = false;
  double peg_radius = 3.0;
  double peg_height = 4.0;
  double peg_clearance = 0.2;
  std::vector<double> weights;
  double margin = 0.9;
  double cell_mm = 0.0;
  std::string weight_pocket;  // --weight-pocket SPEC, empty: none
  bool margin_given = false;  // --margin on the command line: never changed for the user
  SlicerLoopOptions slicer;   // --slicer: fit the infill to a real slicer's G-code
  bool json = false;
  bool quiet = false;
};

std::string hint_for_failure(const design::ToyCheck& c) {
  if (c.margin_mm <= 0)
    return "the centre of mass sits above the righting point 1/(2a): try a larger --height (a "
           "heavier base "
           "relative to U), a denser material for the base, a lower --min-infill, or a larger "
           "--margin limit";
  return "it is too close to the threshold to be reliable: lower --min-infill or --margin, or try "
         "a denser material";
}

// Each part's material, its mass and how to print it.
void print_materials(const design::Design& d, const design::DesignSettings& s) {
  const design::ToyCheck& c = d.check;
  auto line = [](const char* label, const print_model::Material& m, double mass_g) {
    const std::string how = m.print_summary();
    fmt::print("  {}  {} ({:.2f} g/cm³{}), {:.1f} g{}\n", label, m.name, m.density_g_cm3,
               m.extrusion_multiplier != 1.0
                   ? fmt::format(", {:.2f} g/cm³ as printed", m.printed_density_g_cm3())
                   : "",
               mass_g, how.empty() ? "" : "; " + how);
  };
  line("material U   ", s.upper_material(), c.upper.mass_g);
  line("material L   ", s.lower_material(), c.base.mass_g);
}

// --base-material auto: every candidate's figures, and what the chosen base bought.
void print_material_choice(const design::BaseMaterialChoice& choice) {
  for (std::size_t i = 0; i < choice.trials.size(); ++i) {
    const design::MaterialTrial& t = choice.trials[i];
    if (!t.designed) {
      fmt::print("  candidate     {:<12} failed: {}\n", t.material.id, t.failure);
      continue;
    }
    fmt::print(
        "  candidate     {:<12} eq. 23 = {:.4f}, amplitude {:.2f}°, margin {:.2f} mm, lean from "
        "0.1 mm {:.2f}° (U glued 0.1 mm off: {:.2f}°), L {:.1f} g{}{}\n",
        t.material.id, t.fit.objective, t.check.amplitude_deg, t.check.margin_mm,
        t.check.lean_per_0_1mm_deg, t.check.lean_per_0_1mm_glue_deg, t.check.base.mass_g,
        t.check.rights_itself() ? "" : ", does not right itself",
        i == choice.chosen ? "  ← chosen" : "");
  }
  if (choice.gain)
    fmt::print(
        "  heavier base  against {} alone: eq. 23 {:+.4f}, amplitude {:+.2f}°, margin {:+.2f} mm, "
        "lean from 0.1 mm {:+.2f}° (U glued 0.1 mm off: {:+.2f}°), L {:+.1f} g\n",
        choice.trials[*choice.reference].material.id, choice.gain->objective,
        choice.gain->amplitude_deg, choice.gain->margin_mm, choice.gain->lean_per_0_1mm_deg,
        choice.gain->lean_per_0_1mm_glue_deg, choice.gain->base_mass_g);
}

void print_summary(const design::Design& d, const record::DesignInputs& in,
                   const mesh::ValidationReport& v, const std::filesystem::path& folder) {
  const design::ToyCheck& c = d.check;
  const auto& s = in.settings;
  fmt::print("rolypoly design: {}\n", in.mesh_file.string());
  fmt::print("  mesh          {} triangles, {} shell(s){}\n", v.output_triangles, v.shells,
             v.repairs.empty() ? "" : fmt::format(", repaired: {}", fmt::join(v.repairs, "; ")));
  fmt::print("  print         {} ({} perimeters, {:.2f} mm layers, {})\n", s.print.id,
             s.print.perimeters, s.print.layer_height_mm, s.print.infill_pattern);
  print_materials(d, s);
  fmt::print("  density map   {}{}\n", s.density.name,
             s.density.measured ? "" : " — UNMEASURED: nominal % taken as real");
  fmt::print("  upper part U  height {:.1f} mm, footprint radius {:.1f} mm, mass {:.1f} g{}\n",
             d.upper.height_mm, d.upper.footprint_radius_mm, c.upper.mass_g,
             d.upper.peg.present ? ", with socket" : "");
  fmt::print(
      "  base L        a = {:.5f} /mm, r = {:.2f} mm, height {:.2f} mm, mass {:.1f} g ({})\n",
      d.base.a_per_mm, d.base.radius_mm, d.base.height_mm(), c.base.mass_g,
      d.pocket ? "solid, with the weight" : "solid");
  if (d.pocket)
    fmt::print(
        "  weight        {}: {:.2f} g in a {:.2f} mm × {:.2f} mm cavity, floor at z = {:.2f} mm; "
        "{} at plate z {:.2f} mm (rolypoly postprocess inserts it)\n",
        d.pocket->weight.name, d.pocket->weight.mass_g(), 2 * d.pocket->cavity_radius_mm,
        d.pocket->cavity_height_mm, d.pocket->bottom_z_mm, s.printer.pause_gcode,
        d.pocket->closing_plate_z_mm(d.base));
  fmt::print("  infill        {} level(s):", d.levels.size());
  for (const auto& level : d.levels)
    fmt::print(" {:.1f} % ({:.0f} mm³)", level.nominal_percent, level.infill_volume_mm3);
  fmt::print("\n");
  fmt::print("  toy           mass {:.1f} g, centre of mass ({:.3f}, {:.3f}, {:.2f}) mm\n",
             c.whole.mass_g, c.whole.center_of_mass_mm.x(), c.whole.center_of_mass_mm.y(),
             c.whole.center_of_mass_mm.z());
  fmt::print(
      "  balance       righting point 1/(2a) = {:.2f} mm, margin {:.2f} mm, 2a·c_M = {:.3f}\n",
      c.righting_height_mm, c.margin_mm, c.margin_ratio);
  fmt::print(
      "  swing         amplitude atan(2ar) = {:.2f}°, lean from 0.1 mm sideways error {:.2f}° "
      "(from U glued 0.1 mm off the axis {:.2f}°)\n",
      c.amplitude_deg, c.lean_per_0_1mm_deg, c.lean_per_0_1mm_glue_deg);
  fmt::print("  terms         P = {:.4f}, S = {:.4f}, D = {:.4f} rad, {} round(s)\n",
             c.stability_term, c.shape_term, c.amplitude_term, d.rounds);
  for (const std::string& note : d.notes) fmt::print("  note          {}\n", note);
  fmt::print("  verdict       {}\n",
             c.rights_itself() ? "rights itself" : design::to_string(c.balance));
  fmt::print(
      "  files         {}/ (upper.stl, base.stl, toy.3mf for PrusaSlicer/OrcaSlicer, toy.cura.3mf, "
      "regions/, "
      "design.json)\n",
      folder.string());
}

// Issue 3: how the printed toy will behave, in numbers with units; the plots are in report.html.
void print_analysis(const analysis::ToyAnalysis& an, const std::filesystem::path& folder) {
  const analysis::TiltAnalysis& t = an.tilt;
  const analysis::Rocking& r = an.rocking;
  const analysis::ToleranceResult& tol = an.tolerance;
  fmt::print(
      "  tilt          rests {}; rights itself from up to {:.1f}° (worst azimuth {:.0f}°), barrier "
      "{:.2f} mJ\n",
      t.upright ? "upright" : fmt::format("tilted {:.2f}°", t.rest_tilt_deg),
      t.min_righting_tilt_deg, t.min_righting_azimuth_deg, t.min_barrier_mj);
  fmt::print("  contact       leaves the base at {:.1f}° ({} touches, azimuth {:.0f}°)\n",
             t.min_leaves_base_deg, analysis::to_string(t.min_leaves_base_to),
             t.min_leaves_base_azimuth_deg);
  fmt::print(
      "  flat spots    facets {:.3f}° stall {:.2f}°; {:.2f} mm layers: tip flat {:.2f} mm, stall "
      "{:.1f}°\n",
      an.flat.facet_angle_deg, an.flat.facet_stall_deg, an.flat.layer_height_mm,
      an.flat.layer_flat_radius_mm, an.flat.layer_stall_deg);
  fmt::print("  rocking       period {:.3f} s (formula {:.3f} s), settles in {}\n", r.period_s,
             r.formula_period_s,
             r.settle_time_s < 0     ? std::string("more than the simulated time")
             : r.settle_extrapolated ? fmt::format("about {:.1f} s (extrapolated)", r.settle_time_s)
                                     : fmt::format("{:.2f} s", r.settle_time_s));
  fmt::print(
      "  tolerance     rights itself in {:.1f} % of {} printed toys, expected lean {:.2f}° (95 %: "
      "{:.2f}°){}\n",
      100 * tol.all.probability, tol.samples, tol.all.mean_lean_deg, tol.all.p95_lean_deg,
      tol.flagged ? " — FLAGGED" : "");
  for (const std::string& w : an.warnings) fmt::print("  warning       {}\n", w);
  fmt::print("  report        {}\n", (folder / "report.html").string());
}

// The design as it will print: the dome refined so its facets do not stall the toy, and,
// unless the user chose the margin, the margin lowered until the printed layer steps stall it
// less than 1° short of upright (issue 3).
struct PrintedDesign {
  design::Design design;
  design::BaseTessellation tessellation;
  design::DesignSettings settings;  // with the margin the design kept
};

Result<PrintedDesign> design_for_print(const design::PreparedUpper& upper, design::DesignSettings s,
                                       bool margin_given, const ProgressFn& progress) {
  Result<design::Design> result = design::design_toy(upper, s, progress);
  if (!result) return result.error();
  Result<design::BaseTessellation> tessellation = analysis::refine_base_for_flat_spots(*result, s);
  if (!tessellation) return tessellation.error();
  if (!margin_given) {
    const analysis::FlatSpots flat = analysis::analyse_flat_spots(
        result->base_toy, result->base, *tessellation, result->check.whole.center_of_mass_mm.z(),
        s.print.layer_height_mm);
    if (!flat.layers_ok && flat.layer_margin_needed > 0.1 && flat.layer_margin_needed < s.margin) {
      design::DesignSettings tighter = s;
      tighter.margin = std::floor(flat.layer_margin_needed * 1000.0) / 1000.0;
      Result<design::Design> again = design::design_toy(upper, tighter, progress);
      if (again) {
        Result<design::BaseTessellation> t = analysis::refine_base_for_flat_spots(*again, tighter);
        if (t) {
          again->notes.push_back(
              fmt::format("margin limit lowered from {:.3f} to {:.3f} so that the {:.2f} mm layer "
                          "steps of the printed dome "
                          "stall the toy less than 1° short of upright (--margin to choose)",
                          s.margin, tighter.margin, s.print.layer_height_mm));
          s.margin = tighter.margin;
          result = std::move(again);
          tessellation = std::move(t);
        }
      }
    }
  }
  return PrintedDesign{std::move(*result), *tessellation, std::move(s)};
}

int run_design(const DesignArgs& a) {
  Terminal term(detect_terminal(a.quiet));
  auto fail = [&](const Error& e, std::string_view hint = {}) {
    term.finish_progress();
    term.error(e, hint);
    return exit_code_for(e.code);
  };
  if (a.height_mm && a.scale)
    return fail(make_error(ErrorCode::kInvalidArgument, "give --height or --scale, not both"));
  if (a.weights.size() != 0 && a.weights.size() != 3)
    return fail(
        make_error(ErrorCode::kInvalidArgument, "--weights takes three numbers: λ_S,λ_P,λ_D"));

  record::DesignInputs in;
  in.mesh_file = a.mesh;
  in.units = a.units;
  in.height_mm = a.height_mm;
  in.scale = a.scale;
  Result<double> mm = design::parse_units_mm(a.units);
  if (!mm) return fail(mm.error());
  Result<design::UpAxis> up = design::parse_up_axis(a.up);
  if (!up) return fail(up.error());
  in.up = *up;

  const std::filesystem::path profiles = profiles_dir(a.profiles);
  // "auto": the profile measured with PrusaSlicer (the default hand-off) for the print
  // profile's infill pattern, when one ships; the unmeasured nominal mapping otherwise.
  std::string density = a.density;
  if (density == "auto") {
    density = "nominal";
    Result<std::filesystem::path> print_file =
        print_model::find_profile(profiles, "print", a.print);
    if (print_file) {
      Result<print_model::PrintProfile> print = print_model::load_print(*print_file);
      const std::string measured =
          print ? "prusaslicer_" + print->infill_pattern + "_0.4n_0.2l" : "";
      if (print && print_model::find_profile(profiles, "density", measured)) density = measured;
    }
  }
  Result<ProfileSet> set =
      load_profile_set(profiles, a.upper_material.empty() ? a.material : a.upper_material, a.print,
                       a.printer, density);
  if (!set) return fail(set.error());
  design::DesignSettings& s = in.settings;
  s.material = set->material;
  s.print = set->print;
  s.printer = set->printer;
  s.density = set->density;
  s.min_infill_percent = a.min_infill;
  s.margin = a.margin;
  s.cell_mm = a.cell_mm;
  if (a.weights.size() == 3) s.weights = {a.weights[0], a.weights[1], a.weights[2]};
  if (!a.weight_pocket.empty()) {
    Result<design::WeightSpec> weight = design::parse_weight_spec(a.weight_pocket);
    if (!weight) return fail(weight.error());
    s.weight = *weight;
  }
  if (!s.density.measured)
    term.warning(
        fmt::format("density profile \"{}\" is unmeasured: nominal infill % is taken as the real "
                    "volume fraction",
                    s.density.name));

  ProgressFn progress = term.progress();
  report_progress(progress, "reading", 0.0);
  Result<mesh::TriangleMesh> soup = mesh::read_mesh(a.mesh);
  if (!soup) return fail(soup.error());
  const mesh::ValidatedMesh valid = mesh::validate_and_repair(std::move(*soup), {}, progress);
  for (const std::string& r : valid.report.repairs) term.info("repaired: " + r);
  if (!valid.report.is_solid) {
    term.finish_progress();
    for (const mesh::Defect& d : valid.report.defects)
      if (!d.repaired)
        fmt::print(stderr, "  defect: {} × {}{}\n", mesh::to_string(d.kind), d.count,
                   d.where.empty() ? "" : " at " + d.where);
    return fail(
        make_error(ErrorCode::kInvalidMesh, "not a closed solid: " + valid.report.reason, a.mesh));
  }

  design::OrientOptions orient{*mm, *up, a.height_mm, a.scale};
  Result<design::OrientedMesh> oriented = design::orient_and_scale(valid.mesh, orient);
  if (!oriented) return fail(oriented.error());
  in.scale_applied = oriented->scale_applied;
  const double size = mesh::bounding_box(oriented->mesh).size().maxCoeff();
  if (size < 10.0 || size > 2000.0)
    term.warning(
        fmt::format("the model is {:.1f} mm across: check --units, --height or --scale", size));

  in.upper.cut_height_mm = a.cut_height;
  in.upper.peg.enabled = !a.no_peg;
  in.upper.peg.radius_mm = a.peg_radius;
  in.upper.peg.height_mm = a.peg_height;
  in.upper.peg.clearance_mm = a.peg_clearance;
  Result<design::PreparedUpper> upper = design::prepare_upper(oriented->mesh, in.upper);
  if (!upper) return fail(upper.error(), "the mesh could not be cut at the interface");

  std::optional<design::BaseMaterialChoice> choice;
  Result<PrintedDesign> printed = make_error(ErrorCode::kInfeasible, "no design");
  if (a.base_material == "auto") {
    // Every shipped base material (and U's own, the one-material toy), each designed in full.
    std::vector<print_model::Material> candidates{s.material};
    for (const std::string& id : print_model::list_profiles(profiles, "materials")) {
      if (id == s.material.id) continue;
      Result<std::filesystem::path> f = print_model::find_profile(profiles, "materials", id);
      Result<print_model::Material> m =
          f ? print_model::load_material(*f) : Result<print_model::Material>(f.error());
      if (!m) return fail(m.error());
      if (m->base_candidate) candidates.push_back(*m);
    }
    std::vector<design::MaterialTrial> trials;
    std::vector<std::optional<PrintedDesign>> designs;
    for (const print_model::Material& m : candidates) {
      design::DesignSettings candidate = s;
      candidate.base_material = m.id == s.material.id ? std::nullopt : std::optional(m);
      term.info(fmt::format("designing with L in {}", m.name));
      Result<PrintedDesign> p = design_for_print(*upper, candidate, a.margin_given, progress);
      design::MaterialTrial t;
      t.material = m;
      t.designed = p.ok();
      if (p) {
        t.fit = p->design.base_fit;
        t.check = p->design.check;
        t.margin_limit = p->settings.margin;
        designs.push_back(std::move(*p));
      } else {
        t.failure = p.error().message;
        designs.push_back(std::nullopt);
      }
      trials.push_back(std::move(t));
    }
    Result<design::BaseMaterialChoice> chosen =
        design::choose_base_material(std::move(trials), s.material.id);
    if (!chosen) return fail(chosen.error());
    choice = std::move(*chosen);
    printed = std::move(*designs[choice->chosen]);
    in.base_material_choice = choice;
  } else {
    if (!a.base_material.empty() && a.base_material != s.material.id) {
      Result<std::filesystem::path> f =
          print_model::find_profile(profiles, "materials", a.base_material);
      if (!f) return fail(f.error());
      Result<print_model::Material> m = print_model::load_material(*f);
      if (!m) return fail(m.error());
      if (m->id != s.material.id) s.base_material = *m;
    }
    printed = design_for_print(*upper, s, a.margin_given, progress);
  }
  if (!printed) return fail(printed.error());
  s = printed->settings;
  Result<design::Design> result = std::move(printed->design);
  Result<design::BaseTessellation> tessellation = printed->tessellation;
  term.finish_progress();
  design::Design& d = *result;

  const std::filesystem::path folder =
      a.output.empty()
          ? std::filesystem::path(std::filesystem::path(a.mesh).stem().string() + "_toy")
          : std::filesystem::path(a.output);
  if (!a.slicer.slicer.empty()) {
    Result<SlicerLoopResult> loop =
        fit_design_to_slicer(d, in, valid.report, folder, a.slicer, term);
    if (!loop) {
      term.error(loop.error(), "the design folder holds the last round that was written");
      return exit_code_for(loop.error().code);
    }
  } else if (Status w = slicer::write_design_folder(d, in, valid.report, folder); !w) {
    term.error(w.error());
    return kExitOutput;
  }
  const analysis::ToyAnalysis analysis = analysis::analyse_toy(d, s, *tessellation);
  const report::ReportMaterials materials{s.upper_material(), s.lower_material(), choice};
  if (Status w = report::write_toy_report(d, analysis, in.mesh_file.filename().string(), folder,
                                          materials);
      !w) {
    term.error(w.error());
    return kExitOutput;
  }
  if (a.json) {
    fmt::print("{}\n", record::to_json(record::make_design_record(d, in, valid.report)).dump(2));
  } else {
    print_summary(d, in, valid.report, folder);
    if (choice) print_material_choice(*choice);
    print_analysis(analysis, folder);
  }
  if (!d.check.rights_itself()) {
    term.error(make_error(ErrorCode::kNotSelfRighting,
                          fmt::format("the toy would not right itself ({}: 2a·c_M = {:.3f})",
                                      design::to_string(d.check.balance), d.check.margin_ratio)),
               hint_for_failure(d.check));
    return kExitNotSelfRighting;
  }
  return kExitOk;
}

}  // namespace

void add_design_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* cmd = app.add_subcommand("design",
                                     "Design a roly-poly toy: the mesh as the upper part U on a "
                                     "paraboloid base L, balanced by per-region infill density");
  cmd->add_option("mesh", args->mesh, "Closed mesh: STL, OBJ, OFF, PLY or 3MF")->required();
  cmd->add_option("-o,--output", args->output, "Output folder (default: <mesh name>_toy)");
  cmd->add_option("--units", args->units, "Units of the mesh file: mm, cm, m, in")
      ->capture_default_str();
  cmd->add_option("--up", args->up, "The model's up axis: +z, -z, +y, -y, +x, -x")
      ->capture_default_str();
  cmd->add_option("--height", args->height_mm, "Scale the model to this height, mm")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--scale", args->scale, "Or multiply its size by this factor")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--material", args->material,
                  "Material profile id or .json file, for both parts unless one is given below")
      ->capture_default_str();
  cmd->add_option("--upper-material", args->upper_material,
                  "U's material (default --material): e.g. lw_pla, a foaming lightweight PLA");
  cmd->add_option("--base-material", args->base_material,
                  "L's material (default --material): e.g. copperfill, bronzefill, steelfill, "
                  "iron_pla for a heavier base; auto: design with every shipped base material and "
                  "keep the best by eq. 23");
  cmd->add_option("--print", args->print, "Print profile id or .json file")->capture_default_str();
  cmd->add_option("--printer", args->printer, "Printer profile id or .json file")
      ->capture_default_str();
  cmd->add_option(
         "--density-profile", args->density,
         "Measured-density profile id or .json file; auto: measured with PrusaSlicer for the print "
         "profile's pattern, else nominal")
      ->capture_default_str();
  cmd->add_option("--profiles", args->profiles,
                  "Profiles folder (default: the installed profiles)");
  cmd->add_option("--min-infill", args->min_infill, "Lowest infill, nominal %")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--cut-height", args->cut_height,
                  "Interface cut above the model's lowest point, mm")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-peg", args->no_peg, "No alignment peg on L and socket in U");
  cmd->add_option("--peg-radius", args->peg_radius, "Peg radius, mm")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--peg-height", args->peg_height, "Peg height, mm")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--peg-clearance", args->peg_clearance, "Socket clearance, mm")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--weights", args->weights, "λ_S,λ_P,λ_D of eq. 23 (default 0.2,0.2,6)")
      ->delimiter(',')
      ->expected(3);
  CLI::Option* margin =
      cmd->add_option("--margin", args->margin,
                      "Stability limit on 2a·c_M (1 is the threshold); by default lowered "
                      "further when the printed layer steps would stall the toy by 1° or more")
          ->check(CLI::Range(0.1, 1.0))
          ->capture_default_str();
  cmd->add_option("--cell-size", args->cell_mm, "Region grid cell, mm (default: from the size)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
      "--weight-pocket", args->weight_pocket,
      "A weight in a cavity of the base, put in during a pause of the print (the printer "
      "profile's pause_gcode, inserted by rolypoly postprocess): steel-ball:DIAMETER_MM "
      "(7.85 g/cm³), coins:DIAMETER_MM:THICKNESS_MM:COUNT:MASS_G (mass of one coin), or " +
          design::standard_weight_names());
  cmd->add_option(
      "--slicer", args->slicer.slicer,
      "Fit the infill to a real slicer: slice with prusa-slicer or cura-engine, measure the "
      "G-code, "
      "re-solve the infill with the measured material, repeat until the as-sliced centre of mass "
      "meets the axis");
  cmd->add_option("--slicer-rounds", args->slicer.max_rounds, "Most slicing rounds for --slicer")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  cmd->add_option("--slicer-tolerance", args->slicer.tolerance_mm,
                  "As-sliced distance of the centre of mass from the axis to reach, mm")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--slicer-program", args->slicer.program, "The slicer binary (default: on PATH)");
  cmd->add_option("--slicer-config", args->slicer.config,
                  "PrusaSlicer: an .ini to --load (printer, filament)");
  cmd->add_flag("--json", args->json, "Print the design record as JSON on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or notes on stderr");
  cmd->callback([args, margin, &context] {
    args->margin_given = margin->count() > 0;
    context.exit_code = run_design(*args);
  });
}

}  // namespace rolypoly::cli
