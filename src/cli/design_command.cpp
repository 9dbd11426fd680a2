#include <malloc.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/core.h>
#include <fmt/ranges.h>

#include "analysis/design_for_print.h"
#include "analysis/toy_analysis.h"
#include "analysis/verdict.h"
#include "cli/commands.h"
#include "cli/design_summary.h"
#include "cli/exit_codes.h"
#include "cli/profile_paths.h"
#include "cli/terminal.h"
#include "cli/user_config.h"
#include "cli/validators.h"
#include "design/base_material_choice.h"
#include "design/design_toy.h"
#include "design/gluing_jig.h"
#include "design/orientation.h"
#include "design/standing.h"
#include "design/upper_part.h"
#include "design/weight_pocket.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"
#include "mesh/write_stl.h"
#include "print_model/density_choice.h"
#include "record/make_record.h"
#include "record/previous_design.h"
#include "report/toy_report.h"
#include "slicer/design_folder.h"
#include "slicer/plate.h"
#include "slicer/slice_job.h"
#include "threemf/threemf_reader.h"
#include "verify/slicer_loop.h"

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
  bool peg = false;  // --peg; by default the printed jig places U (design/gluing_jig.h)
  bool no_peg = false;
  double peg_radius = 3.0;
  double peg_height = 4.0;
  double peg_clearance = 0.2;
  std::vector<double> weights;
  double margin = 0.9;
  double cell_mm = 0.0;
  std::string weight_pocket;          // --weight-pocket SPEC, empty: none
  bool margin_given = false;          // --margin on the command line: never changed for the user
  verify::SlicerLoopOptions slicer;   // --slicer: fit the infill to a real slicer's G-code
  double min_success_percent = 95.0;  // of simulated prints that must right themselves
  bool json = false;
  bool quiet = false;
  bool verbose = false;
};

// What to change when the toy fails, pointing only the ways that help: a larger --margin
// limit only below its most (1), and never an option whose change would not move the verdict.
std::string hint_for_failure(const analysis::Verdict& v, const analysis::ToyAnalysis& an,
                             const design::DesignSettings& s) {
  switch (v.kind) {
    case analysis::VerdictKind::kFalls:
      return fmt::format(
          "the centre of mass sits above the righting point 1/(2a): try a larger --height (a "
          "heavier base relative to U), a denser material for the base, or a lower --min-infill "
          "(now {:.0f} %)",
          s.min_infill_percent);
    case analysis::VerdictKind::kRestsTilted:
      return "it comes to rest leaning: the centre of mass is off the axis or the base is too "
             "flat; try a larger --height, or a lower --margin (a rounder base)";
    case analysis::VerdictKind::kUnreliable:
      return an.tolerance.advice.empty()
                 ? fmt::format(
                       "a lower --margin limit (now {:.3f}) leaves more room for print "
                       "errors; or accept fewer with --min-success",
                       s.margin)
                 : an.tolerance.advice + "; or accept fewer with --min-success";
    case analysis::VerdictKind::kRightsItself:
      break;
  }
  return {};
}

// Every option checked before any work (README "Exit codes": 2).
Status validate_args(const DesignArgs& a) {
  if (a.height_mm && a.scale)
    return make_error(ErrorCode::kInvalidArgument, "give --height or --scale, not both");
  if (!a.weights.empty() && a.weights.size() != 3)
    return make_error(ErrorCode::kInvalidArgument, "--weights takes three numbers: λ_S,λ_P,λ_D");
  if (Result<double> mm = design::parse_units_mm(a.units); !mm) return mm.error();
  if (Result<design::UpAxis> up = design::parse_up_axis(a.up); !up) return up.error();
  if (!a.slicer.slicer.empty())
    if (Result<slicer::SlicerKind> k = slicer::parse_slicer_kind(a.slicer.slicer); !k)
      return make_error(ErrorCode::kInvalidArgument, "--slicer: " + k.error().message);
  if (!a.slicer.config.empty() && !std::filesystem::is_regular_file(a.slicer.config))
    return make_error(ErrorCode::kInvalidArgument,
                      "--slicer-config: no such file; give the .ini PrusaSlicer should --load",
                      a.slicer.config);
  if (!a.weight_pocket.empty())
    if (Result<design::WeightSpec> w = design::parse_weight_spec(a.weight_pocket); !w)
      return w.error();
  return ok_status();
}

// The slicer whose measured density curve "auto" picks: the one the toy is fitted to.
std::string_view density_slicer(const DesignArgs& a) {
  Result<slicer::SlicerKind> k = slicer::parse_slicer_kind(a.slicer.slicer);
  return k && *k == slicer::SlicerKind::kCuraEngine ? print_model::kCuraEngineDensityPrefix
                                                    : print_model::kPrusaSlicerDensityPrefix;
}

Status load_settings(const DesignArgs& a, design::DesignSettings& s) {
  const ProfilesFolder folder = find_profiles_folder(a.profiles);
  if (Status found = check_profiles_folder(folder); !found) return found.error();
  const std::filesystem::path profiles = folder.path;
  std::string density = a.density;
  if (density == "auto") {
    Result<std::filesystem::path> print_file =
        print_model::find_profile(profiles, "print", a.print);
    Result<print_model::PrintProfile> print =
        print_file ? print_model::load_print(*print_file)
                   : Result<print_model::PrintProfile>(print_file.error());
    // A print profile that does not load is reported by load_profile_set below.
    density = print ? print_model::resolve_density_id(profiles, density, *print, density_slicer(a))
                    : "nominal";
  }
  Result<ProfileSet> set =
      load_profile_set(profiles, a.upper_material.empty() ? a.material : a.upper_material, a.print,
                       a.printer, density);
  if (!set) return set.error();
  s.material = set->material;
  s.print = set->print;
  s.printer = set->printer;
  s.density = set->density;
  s.min_infill_percent = a.min_infill;
  s.margin = a.margin;
  s.cell_mm = a.cell_mm;
  if (a.weights.size() == 3) s.weights = {a.weights[0], a.weights[1], a.weights[2]};
  if (!a.weight_pocket.empty()) s.weight = *design::parse_weight_spec(a.weight_pocket);
  if (!a.base_material.empty() && a.base_material != "auto" && a.base_material != s.material.id) {
    Result<std::filesystem::path> f =
        print_model::find_profile(profiles, "materials", a.base_material);
    if (!f) return f.error();
    Result<print_model::Material> m = print_model::load_material(*f);
    if (!m) return m.error();
    if (m->id != s.material.id) s.base_material = *m;
  }
  return ok_status();
}

// --base-material auto: every shipped base material (and U's own, the one-material toy),
// each designed in full; the best by eq. 23 is kept (design/base_material_choice.h).
Result<analysis::PrintDesign> design_with_best_base(const DesignArgs& a,
                                                    const design::PreparedUpper& upper,
                                                    record::DesignInputs& in, Terminal& term,
                                                    const analysis::PrintDesignOptions& options,
                                                    const ProgressFn& progress) {
  const design::DesignSettings& s = in.settings;
  const std::filesystem::path profiles = profiles_dir(a.profiles);
  std::vector<print_model::Material> candidates{s.material};
  for (const std::string& id : print_model::list_profiles(profiles, "materials")) {
    if (id == s.material.id) continue;
    Result<std::filesystem::path> f = print_model::find_profile(profiles, "materials", id);
    Result<print_model::Material> m =
        f ? print_model::load_material(*f) : Result<print_model::Material>(f.error());
    if (!m) return m.error();
    if (m->base_candidate) candidates.push_back(*m);
  }
  // U is the same in every candidate: its model is made once.
  Result<design::UpperModel> model = design::model_upper(upper, s, progress);
  if (!model) return model.error();
  std::vector<design::MaterialTrial> trials;
  std::vector<std::optional<analysis::PrintDesign>> designs;
  for (const print_model::Material& m : candidates) {
    design::DesignSettings candidate = s;
    candidate.base_material = m.id == s.material.id ? std::nullopt : std::optional(m);
    term.info(fmt::format("designing with L in {}", m.name));
    Result<analysis::PrintDesign> p =
        analysis::design_for_print(upper, *model, candidate, options, progress);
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
  if (!chosen) return chosen.error();
  in.base_material_choice = *chosen;
  return std::move(*designs[chosen->chosen]);
}

// The mesh read, validated and repaired; a mesh that is not a closed solid has its defects
// listed on stderr.
Result<mesh::ValidatedMesh> read_solid(const std::string& file, Terminal& term,
                                       const ProgressFn& progress) {
  report_progress(progress, "reading", 0.0);
  Result<mesh::TriangleMesh> soup = mesh::read_mesh(file);
  if (!soup) return soup.error();
  if (std::filesystem::path(file).extension() == ".3mf")
    if (Result<threemf::SkippedVolumes> skipped = threemf::skipped_volumes_of_3mf(file);
        skipped && skipped->count > 0) {
      std::string kinds;
      for (const auto& [kind, n] : skipped->kinds)
        kinds += fmt::format("{}{} × {}", kinds.empty() ? "" : ", ", kind, n);
      term.warning(
          fmt::format("{} holds {} volume(s) that are not parts of the model ({}): only "
                      "its model parts are read",
                      file, skipped->count, kinds));
    }
  mesh::ValidatedMesh valid = mesh::validate_and_repair(std::move(*soup), {}, progress);
  for (const std::string& r : valid.report.repairs) term.info("repaired: " + r);
  if (!valid.report.is_solid) {
    term.finish_progress();
    for (const mesh::Defect& d : valid.report.defects)
      if (!d.repaired)
        fmt::print(stderr, "  defect: {} × {}{}\n", mesh::to_string(d.kind), d.count,
                   d.where.empty() ? "" : " at " + d.where);
    return make_error(ErrorCode::kInvalidMesh, "not a closed solid: " + valid.report.reason, file);
  }
  return valid;
}

// A model far from toy size was most likely read in the wrong units: say which would give a
// toy-sized model (20 mm to 500 mm across).
void warn_about_size(const DesignArgs& a, double size_mm, double mm_per_unit, Terminal& term) {
  if (size_mm >= 5.0 && size_mm <= 1000.0) return;
  std::string likely;
  if (!a.height_mm && !a.scale) {
    const double raw = size_mm / mm_per_unit;
    for (const auto& [name, mm] : {std::pair<const char*, double>{"mm", 1.0},
                                   {"cm", 10.0},
                                   {"in", 25.4},
                                   {"m", 1000.0},
                                   {"um", 0.001}})
      if (name != a.units && raw * mm >= 20.0 && raw * mm <= 500.0) {
        likely = fmt::format(": is the file in {}? --units {} makes it {:.0f} mm; or give --height",
                             name, name, raw * mm);
        break;
      }
    if (likely.empty()) likely = ": check --units, or give --height";
  } else {
    likely = ": check --height or --scale";
  }
  term.warning(fmt::format("the model is {:.1f} mm across as read (--units {}){}", size_mm, a.units,
                           likely));
}

// The largest --height (or --scale) that would fit, from the scale the parts may still grow;
// parts do not scale exactly with the model (walls, the base's fit): 3 % are kept in hand.
struct FitHint {
  std::string text;
  std::optional<double> height_mm;  // the --height suggested (none for --scale)
};

FitHint fit_hint(const DesignArgs& a, double model_height_mm, double scale_to_fit) {
  const double factor = 0.97 * scale_to_fit;
  if (a.scale)
    return {fmt::format("the largest --scale that fits is about {:.3g}", *a.scale * factor), {}};
  const double height = std::floor(model_height_mm * factor);
  return {fmt::format("the largest --height that fits is about {:.0f} mm", height), height};
}

// Before any design work: U alone, with a base as wide as its footprint, must fit the printer.
Status check_upper_fits(const DesignArgs& a, const design::PreparedUpper& u, double model_height,
                        const print_model::PrinterProfile& printer, FitHint& hint) {
  const Vec3 size = mesh::bounding_box(u.mesh).size();
  const double base_width = 2 * u.footprint_radius_mm;
  const slicer::BuildVolumeFit fit =
      slicer::build_volume_fit(size, Vec3(base_width, base_width, 0.25 * base_width), printer);
  if (fit.fits()) return ok_status();
  hint = fit_hint(a, model_height, fit.scale_to_fit);
  return make_error(ErrorCode::kInfeasible, "the toy does not fit the printer: " + fit.binding);
}

Status check_toy_fits(const DesignArgs& a, const design::Design& d, double model_height,
                      const print_model::PrinterProfile& printer, FitHint& hint) {
  const slicer::Placement p =
      slicer::place_on_bed(d.upper_toy, d.base_toy, d.base.height_mm(), printer);
  const Vec3 u = mesh::bounding_box(slicer::transformed(d.upper_toy, p.upper)).size();
  const Vec3 b = mesh::bounding_box(slicer::transformed(d.base_toy, p.base)).size();
  const slicer::BuildVolumeFit fit = slicer::build_volume_fit(u, b, printer);
  if (fit.fits()) return ok_status();
  hint = fit_hint(a, model_height, fit.scale_to_fit);
  return make_error(ErrorCode::kInfeasible, "the toy does not fit the printer: " + fit.binding);
}

std::filesystem::path output_folder(const DesignArgs& a) {
  if (!a.output.empty()) return a.output;
  return std::filesystem::path(a.mesh).stem().string() + "_toy";
}

// The report's files, listed in design.json as rolypoly's.
std::vector<std::string> report_files(const report::ToyReport& r) {
  std::vector<std::string> names{"report.html"};
  for (const auto& [name, svg] : r.svgs) names.push_back(name);
  return names;
}

struct Designed {
  mesh::ValidatedMesh valid;
  double model_height_mm = 0.0;
  analysis::PrintDesign print;
};

// Reading, orienting, cutting and designing: everything before the folder is written.
// `warn`: say on stderr what the user should know (off for a trial design).
Result<Designed> design_from_args(const DesignArgs& a, record::DesignInputs& in, Terminal& term,
                                  const ProgressFn& progress, FitHint& hint, bool warn = true) {
  Result<mesh::ValidatedMesh> valid = read_solid(a.mesh, term, progress);
  if (!valid) return valid.error();
  const double mm = *design::parse_units_mm(a.units);
  design::OrientOptions orient{mm, in.up, a.height_mm, a.scale};
  Result<design::OrientedMesh> oriented = design::orient_and_scale(valid->mesh, orient);
  if (!oriented) return oriented.error();
  in.scale_applied = oriented->scale_applied;
  const Vec3 size = mesh::bounding_box(oriented->mesh).size();
  if (warn) warn_about_size(a, size.maxCoeff(), mm, term);
  if (Result<design::Standing> st = design::standing(oriented->mesh);
      warn && st && st->depth_mm < 0) {
    // At the size designed: the cut that makes the footprint depends on it.
    mesh::TriangleMesh in_mm = valid->mesh;
    for (Vec3& v : in_mm.vertices) v *= oriented->scale_applied;
    const std::optional<design::UpAxis> likely = design::likely_up_axis(in_mm, in.up);
    term.warning(fmt::format(
        "as --up {} turns it, the model would tip over on its own (its centre of mass is {:.1f} "
        "mm outside what it stands on): is it on its nose or its side?{}",
        design::to_string(in.up), -st->depth_mm,
        likely ? fmt::format(" --up {} stands it up", design::to_string(*likely)) : ""));
  }

  in.upper.cut_height_mm = a.cut_height;
  in.upper.peg.enabled = a.peg && !a.no_peg;
  in.upper.peg.radius_mm = a.peg_radius;
  in.upper.peg.height_mm = a.peg_height;
  in.upper.peg.clearance_mm = a.peg_clearance;
  Result<design::PreparedUpper> upper = design::prepare_upper(oriented->mesh, in.upper);
  if (!upper) {
    hint.text = "the mesh could not be cut at the interface";
    return upper.error();
  }
  if (Status fits = check_upper_fits(a, *upper, size.z(), in.settings.printer, hint); !fits)
    return fits.error();
  // U is cut: the whole mesh, as read and as oriented, is not needed again, and its memory is
  // the design's (the report stays).
  valid->mesh = {};
  oriented->mesh = {};
  if (warn && upper->peg.present)
    term.warning(
        "with --peg, L stands on its peg when printed flat top down: print L with supports (or "
        "leave --peg out: the printed jig places U and both parts print flat)");

  analysis::PrintDesignOptions options;
  options.margin_fixed = a.margin_given;
  Result<analysis::PrintDesign> designed =
      a.base_material == "auto"
          ? design_with_best_base(a, *upper, in, term, options, progress)
          : analysis::design_for_print(*upper, in.settings, options, progress);
  if (!designed) return designed.error();
  in.settings = designed->settings;
  if (Status fits = check_toy_fits(a, designed->design, size.z(), in.settings.printer, hint); !fits)
    return fits.error();
  return Designed{std::move(*valid), size.z(), std::move(*designed)};
}

analysis::ToyAnalysis analyse(const design::Design& d, const DesignArgs& a,
                              const design::DesignSettings& s,
                              const design::BaseTessellation& tessellation) {
  analysis::AnalysisSettings settings;
  settings.tolerance.required_probability = a.min_success_percent / 100.0;
  return analysis::analyse_toy(d, s, tessellation, settings);
}

int run_design(const DesignArgs& a) {
  Terminal term(detect_terminal(a.quiet));
  std::string hint;
  auto fail = [&](const Error& e) {
    term.finish_progress();
    term.error(e, hint);
    return exit_code_for(e.code);
  };
  if (Status valid = validate_args(a); !valid) return fail(valid.error());
  record::DesignInputs in;
  in.mesh_file = a.mesh;
  in.units = a.units;
  in.height_mm = a.height_mm;
  in.scale = a.scale;
  in.up = *design::parse_up_axis(a.up);
  if (Status loaded = load_settings(a, in.settings); !loaded) return fail(loaded.error());
  design::DesignSettings& s = in.settings;
  if (!s.density.measured)
    term.warning(
        fmt::format("density profile \"{}\" is unmeasured: nominal infill % is taken as the real "
                    "volume fraction",
                    s.density.name));

  ProgressFn progress = term.progress();
  FitHint fit;
  Result<Designed> designed = design_from_args(a, in, term, progress, fit);
  // The suggested height, checked by designing the toy at it (twice at most: the first
  // guess knows U alone).
  for (int trial = 0; trial < 2 && !designed && fit.height_mm; ++trial) {
    DesignArgs at = a;
    at.height_mm = *fit.height_mm;
    record::DesignInputs trial_inputs = in;
    FitHint again;
    if (design_from_args(at, trial_inputs, term, {}, again, false)) {
      fit.text = fmt::format(
          "the largest --height that fits is about {:.0f} mm (the toy designed at {:.0f} mm fits "
          "the {})",
          *fit.height_mm, *fit.height_mm, s.printer.name);
      break;
    }
    if (!again.height_mm || *again.height_mm >= *fit.height_mm) break;
    fit = again;
  }
  hint = fit.text;
  if (!designed) return fail(designed.error());
  term.finish_progress();
  design::Design& d = designed->print.design;
  const mesh::ValidationReport& validation = designed->valid.report;
  const design::BaseTessellation& tessellation = designed->print.tessellation;
  const std::filesystem::path folder = output_folder(a);

  analysis::ToyAnalysis an = analyse(d, a, s, tessellation);
  // The design's working memory, freed on the layer model's threads too, goes back to the
  // system before the output files take theirs: the peak is the larger of the two, not the sum.
  malloc_trim(0);
  analysis::Verdict verdict = analysis::toy_verdict(d.check, an, a.min_success_percent / 100.0);
  if (Status removed = record::remove_previous_design(folder); !removed) {
    term.error(removed.error());
    return kExitOutput;
  }
  record::DesignFiles files;
  SummaryExtras extras;
  extras.verbose = a.verbose;
  if (verdict.ok() && !a.slicer.slicer.empty()) {
    Result<verify::SlicerLoopResult> loop = verify::fit_design_to_slicer(
        d, s, folder, a.slicer,
        [&](const design::Design& round) {
          return slicer::write_design_folder(round, in, validation, folder);
        },
        [&](std::string_view line) { term.info(line); });
    if (!loop) {
      term.error(loop.error(), "the design folder holds the last round that was written");
      return exit_code_for(loop.error().code);
    }
    files.extra.push_back(loop->gcode.filename().string());
    extras.print_time_s = loop->print_time_s;
    extras.slicer = a.slicer.slicer;
    extras.gcode = loop->gcode;
    an = analyse(d, a, s, tessellation);
    verdict = analysis::toy_verdict(d.check, an, a.min_success_percent / 100.0);
  }
  in.verdict = verdict;
  files.printable = verdict.ok();
  // Without a peg, a printed jig sets U's place on L (design/gluing_jig.h).
  std::optional<design::GluingJig> jig;
  if (files.printable && !d.upper.peg.present) {
    Result<design::GluingJig> made = design::gluing_jig(d.upper_toy, d.base);
    if (made) {
      jig = std::move(*made);
      files.extra.push_back("jig.stl");
    } else {
      term.warning("no gluing jig: " + made.error().describe() +
                   "; glue U where report.html shows");
    }
  }
  extras.jig = jig.has_value();
  report::ReportOptions report_options;
  report_options.verdict = verdict;
  report_options.materials = {s.upper_material(), s.lower_material(), in.base_material_choice};
  report_options.jig = jig.has_value();
  const report::ToyReport page =
      report::toy_report(d, an, in.mesh_file.filename().string(), report_options);
  const std::vector<std::string> page_files = report_files(page);
  files.extra.insert(files.extra.end(), page_files.begin(), page_files.end());
  if (!files.printable)
    for (const char* stale : {"upper.stl", "base.stl", "toy.3mf", "toy.cura.3mf"})
      std::filesystem::remove(folder / stale);  // the loop's rounds, when it ran
  if (Status w = slicer::write_design_folder(d, in, validation, folder, files); !w) {
    term.error(w.error());
    return kExitOutput;
  }
  if (jig)
    if (Status w =
            mesh::write_stl(jig->mesh, folder / "jig.stl",
                            "rolypoly gluing jig: lay it on L's top, U's foot in its cut-out");
        !w) {
      term.error(w.error());
      return kExitOutput;
    }
  if (Status w =
          report::write_toy_report(d, an, in.mesh_file.filename().string(), folder, report_options);
      !w) {
    term.error(w.error());
    return kExitOutput;
  }
  if (a.json) {
    fmt::print("{}\n",
               record::to_json(record::make_design_record(d, in, validation, files)).dump(2));
  } else {
    print_design_summary(d, in, validation, an, verdict, folder, extras);
  }
  if (!verdict.ok()) {
    std::string headline = verdict.headline;
    headline[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(headline[0])));
    term.error(make_error(ErrorCode::kNotSelfRighting,
                          fmt::format("the toy fails: it {} (2a·c_M = {:.3f}); no printable "
                                      "files were written",
                                      headline, d.check.margin_ratio)),
               hint_for_failure(verdict, an, s));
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
  cmd->add_option("--units", args->units, "Units of the mesh file: mm, cm, m, in, um")
      ->capture_default_str();
  cmd->add_option("--up", args->up, "The model's up axis: +z, -z, +y, -y, +x, -x")
      ->capture_default_str();
  cmd->add_option("--height", args->height_mm, "Scale the model to this height, mm")
      ->check(positive("mm", "--height 80"));
  cmd->add_option("--scale", args->scale, "Or multiply its size by this factor")
      ->check(positive("", "--scale 0.5"));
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
      ->check(within(0, 100, "%"))
      ->capture_default_str();
  cmd->add_option("--cut-height", args->cut_height,
                  "Interface cut above the model's lowest point, mm")
      ->check(positive("mm", "--cut-height 1.5"));
  cmd->add_flag("--peg", args->peg,
                "An alignment peg on L's top and a socket in U instead of the gluing jig; L then "
                "stands on its peg when printed flat top down: print L with supports");
  cmd->add_flag("--no-peg", args->no_peg, "No alignment peg (the default: jig.stl places U)");
  cmd->add_option("--peg-radius", args->peg_radius, "Peg radius, mm")
      ->check(positive("mm", "--peg-radius 3"))
      ->capture_default_str();
  cmd->add_option("--peg-height", args->peg_height, "Peg height, mm")
      ->check(positive("mm", "--peg-height 4"))
      ->capture_default_str();
  cmd->add_option("--peg-clearance", args->peg_clearance, "Socket clearance, mm")
      ->check(non_negative("mm"))
      ->capture_default_str();
  cmd->add_option("--weights", args->weights, "λ_S,λ_P,λ_D of eq. 23 (default 0.2,0.2,6)")
      ->delimiter(',')
      ->expected(3);
  CLI::Option* margin =
      cmd->add_option("--margin", args->margin,
                      "Stability limit on 2a·c_M (1 is the threshold); by default lowered "
                      "further when the printed layer steps would stall the toy by 1° or more")
          ->check(within(0.1, 1.0, ""))
          ->capture_default_str();
  cmd->add_option("--cell-size", args->cell_mm, "Region grid cell, mm (default: from the size)")
      ->check(non_negative("mm"));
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
      ->check(within(1, 10, "rounds"))
      ->capture_default_str();
  cmd->add_option("--slicer-tolerance", args->slicer.tolerance_mm,
                  "As-sliced distance of the centre of mass from the axis to reach, mm")
      ->check(positive("mm", "--slicer-tolerance 0.05"))
      ->capture_default_str();
  cmd->add_option("--slicer-program", args->slicer.program, "The slicer binary (default: on PATH)");
  cmd->add_option("--slicer-config", args->slicer.config,
                  "PrusaSlicer: an .ini to --load (printer, filament)");
  cmd->add_flag("--json", args->json, "Print the design record as JSON on stdout");
  cmd->add_option("--min-success", args->min_success_percent,
                  "Share of simulated prints (print and assembly errors) that must right "
                  "themselves, %; below it the design fails (exit 5)")
      ->check(within(0, 100, "%"))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or notes on stderr");
  cmd->add_flag("-v,--verbose", args->verbose,
                "Also print the physics: centre of mass, balance, P, S, D, tilt, rocking");
  cmd->callback([cmd, args, margin, &context] {
    args->margin_given = margin->count() > 0;
    Result<UserConfig> config = load_user_config();
    if (!config) {
      Terminal(detect_terminal(args->quiet))
          .error(config.error(), "fix the file, or move it away to use the built-in defaults");
      context.exit_code = kExitInput;
      return;
    }
    auto from_config = [&](const char* option, std::string& value,
                           const std::optional<std::string>& configured) {
      if (configured && cmd->get_option(option)->count() == 0) value = *configured;
    };
    from_config("--printer", args->printer, config->printer);
    from_config("--material", args->material, config->material);
    from_config("--print", args->print, config->print);
    from_config("--profiles", args->profiles, config->profiles);
    context.exit_code = run_design(*args);
  });
}

}  // namespace rolypoly::cli
