#include "cli/design_summary.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <fmt/core.h>
#include <fmt/ranges.h>

namespace rolypoly::cli {
namespace {

// "1 h 23 min", "12 min", "45 s".
std::string format_duration(double seconds) {
  const long s = std::lround(seconds);
  if (s < 60) return fmt::format("{} s", s);
  const long minutes = (s + 30) / 60;
  if (minutes < 60) return fmt::format("{} min", minutes);
  return fmt::format("{} h {} min", minutes / 60, minutes % 60);
}

void print_physics(const design::Design& d, const record::DesignInputs& in) {
  const design::ToyCheck& c = d.check;
  const auto& s = in.settings;
  fmt::print("  print         {} ({} perimeters, {:.2f} mm layers, {})\n", s.print.id,
             s.print.perimeters, s.print.layer_height_mm, s.print.infill_pattern);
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
  if (s.density.measured) fmt::print("  density map   {}\n", s.density.name);
  fmt::print("  upper part U  height {:.1f} mm, footprint radius {:.1f} mm, mass {:.1f} g{}\n",
             d.upper.height_mm, d.upper.footprint_radius_mm, c.upper.mass_g,
             d.upper.peg.present ? ", with socket" : "");
  fmt::print(
      "  base L        a = {:.5f} /mm, r = {:.2f} mm, height {:.2f} mm, mass {:.1f} g ({})\n",
      d.base.a_per_mm, d.base.radius_mm, d.base.height_mm(), c.base.mass_g,
      d.pocket ? "solid, with the weight" : "solid");
  fmt::print("  infill        {} level(s):", d.levels.size());
  for (const auto& level : d.levels)
    fmt::print(" {:.1f} % ({:.0f} mm³)", level.nominal_percent, level.infill_volume_mm3);
  fmt::print("\n");
  fmt::print("  centre        of mass ({:.3f}, {:.3f}, {:.2f}) mm\n", c.whole.center_of_mass_mm.x(),
             c.whole.center_of_mass_mm.y(), c.whole.center_of_mass_mm.z());
  fmt::print(
      "  balance       righting point 1/(2a) = {:.2f} mm, margin {:.2f} mm, 2a·c_M = {:.3f}\n",
      c.righting_height_mm, c.margin_mm, c.margin_ratio);
  fmt::print(
      "  swing         amplitude atan(2ar) = {:.2f}°, lean from 0.1 mm sideways error {:.2f}° "
      "(from U glued 0.1 mm off the axis {:.2f}°)\n",
      c.amplitude_deg, c.lean_per_0_1mm_deg, c.lean_per_0_1mm_glue_deg);
  fmt::print("  terms         P = {:.4f}, S = {:.4f}, D = {:.4f} rad, {} round(s)\n",
             c.stability_term, c.shape_term, c.amplitude_term, d.rounds);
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

void print_analysis(const analysis::ToyAnalysis& an) {
  const analysis::TiltAnalysis& t = an.tilt;
  const analysis::Rocking& r = an.rocking;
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
  const analysis::ToleranceResult& tol = an.tolerance;
  fmt::print(
      "  tolerance     rights itself in {:.1f} % of {} printed toys, expected lean {:.2f}° (95 %: "
      "{:.2f}°)\n",
      100 * tol.all.probability, tol.samples, tol.all.mean_lean_deg, tol.all.p95_lean_deg);
}

// How the parts go together, from the alignment features the design has.
std::string assembly_line(const design::Design& d, bool jig) {
  if (d.upper.peg.present)
    return fmt::format(
        "glue U's flat bottom onto L's flat top, L's {:.1f} mm peg in U's socket (it sets the "
        "place)",
        2 * d.upper.peg.radius_mm);
  const double shift = d.shift_mm.norm();
  if (jig)
    return fmt::format(
        "print jig.stl too; lay it on L's flat top, skirt over the rim, and glue U's foot into "
        "its cut-out: it puts U {:.2f} mm off L's centre, where the design needs it",
        shift);
  if (shift > 0.005)
    return fmt::format(
        "glue U's flat bottom onto L's flat top, U's footprint centre {:.2f} mm ({:+.2f}, "
        "{:+.2f}) mm from L's centre (report.html shows where)",
        shift, d.shift_mm.x(), d.shift_mm.y());
  return "glue U's flat bottom onto L's flat top, centred (report.html shows where)";
}

}  // namespace

double filament_length_m(double mass_g, double density_g_cm3, double diameter_mm) {
  const double area_mm2 = std::numbers::pi * 0.25 * diameter_mm * diameter_mm;
  return mass_g / (density_g_cm3 / 1000.0) / area_mm2 / 1000.0;
}

void print_design_summary(const design::Design& d, const record::DesignInputs& in,
                          const mesh::ValidationReport& v, const analysis::ToyAnalysis& an,
                          const analysis::Verdict& verdict, const std::filesystem::path& folder,
                          const SummaryExtras& extras) {
  const design::ToyCheck& c = d.check;
  const auto& s = in.settings;
  const double weight_g = d.pocket ? d.pocket->weight.mass_g() : 0.0;
  const double upper_g = c.upper.mass_g, base_g = c.base.mass_g - weight_g;
  const double toy_height = d.base.height_mm() + d.upper.height_mm;
  std::string headline = verdict.headline;
  if (!headline.empty()) headline[0] = static_cast<char>(std::tolower(headline[0]));
  fmt::print("rolypoly design: {}\n", in.mesh_file.string());
  fmt::print("  mesh          {} triangles, {} shell(s){}\n", v.output_triangles, v.shells,
             v.repairs.empty() ? "" : fmt::format(", repaired: {}", fmt::join(v.repairs, "; ")));
  fmt::print("  verdict       {}\n", headline);
  if (!s.density.measured)
    fmt::print("  density map   {} — UNMEASURED: nominal % taken as real\n", s.density.name);
  fmt::print("  toy           {:.1f} mm tall, {:.0f} mm wide at the base, {:.1f} g{}\n", toy_height,
             2 * d.base.radius_mm, c.whole.mass_g,
             d.pocket ? fmt::format(" with the {:.1f} g weight", weight_g) : "");
  fmt::print(
      "  print U       upper.stl standing on its flat cut face, {:.1f} mm tall: {:.1f} g of {} "
      "({:.2f} m of 1.75 mm filament), infill by region as in toy.3mf\n",
      d.upper.height_mm, upper_g, s.upper_material().name,
      filament_length_m(upper_g, s.upper_material().printed_density_g_cm3()));
  fmt::print(
      "  print L       base.stl on its flat top, dome up (no supports), {:.1f} mm tall: {:.1f} g "
      "of {} ({:.2f} m), solid (100 % infill)\n",
      d.base.height_mm(), base_g, s.lower_material().name,
      filament_length_m(base_g, s.lower_material().printed_density_g_cm3()));
  if (d.pocket)
    fmt::print(
        "  weight        {}: {:.2f} g in a {:.2f} mm × {:.2f} mm cavity, floor at z = {:.2f} mm; "
        "put it in when L's print pauses ({} at plate z {:.2f} mm, rolypoly postprocess inserts "
        "it)\n",
        d.pocket->weight.name, d.pocket->weight.mass_g(), 2 * d.pocket->cavity_radius_mm,
        d.pocket->cavity_height_mm, d.pocket->bottom_z_mm, s.printer.pause_gcode,
        d.pocket->closing_plate_z_mm(d.base));
  if (extras.print_time_s)
    fmt::print("  print time    {} for both parts ({}, {})\n",
               format_duration(*extras.print_time_s), extras.slicer,
               extras.gcode.filename().string());
  fmt::print("  assemble      {}\n", assembly_line(d, extras.jig));
  fmt::print("  swing         up to {:.0f}°; 0.1 mm of sideways error leans it {:.1f}°\n",
             c.amplitude_deg, c.lean_per_0_1mm_deg);
  if (extras.verbose) {
    print_physics(d, in);
    if (in.base_material_choice) print_material_choice(*in.base_material_choice);
    print_analysis(an);
  }
  for (const std::string& note : d.notes) fmt::print("  note          {}\n", note);
  for (const std::string& w : an.warnings) fmt::print("  warning       {}\n", w);
  if (verdict.ok())
    fmt::print(
        "  files         {}/: toy.3mf (PrusaSlicer, OrcaSlicer), toy.cura.3mf (Cura), upper.stl, "
        "base.stl, {}regions/, design.json\n",
        folder.string(), extras.jig ? "jig.stl, " : "");
  else
    fmt::print(
        "  files         {}/: design.json and the report only (no printable files for a "
        "toy that fails)\n",
        folder.string());
  fmt::print("  report        {}\n", (folder / "report.html").string());
}

}  // namespace rolypoly::cli
