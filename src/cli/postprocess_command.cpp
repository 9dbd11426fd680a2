// rolypoly postprocess FILE.gcode: the post-processing script PrusaSlicer, OrcaSlicer and
// (through slicer_plugin/cura) Cura run on every export. Finds the design, measures the
// toy the G-code prints, corrects the sparse infill when needed, writes a report into the
// header and replaces the file atomically; fails the export (exit 5) when the toy would
// not right itself, leaving the slicer's file as it was.

#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/terminal.h"
#include "postprocess/design_lookup.h"
#include "postprocess/postprocess.h"
#include "postprocess/weight_pause.h"
#include "record/design_record.h"

namespace rolypoly::cli {
namespace {

using nlohmann::ordered_json;

struct PostprocessArgs {
  std::string gcode_path;
  std::string design_path;
  std::optional<double> filament_diameter_mm;
  bool check_only = false;
  bool no_correct = false;
  double max_lean_deg = design::kDefaultMaxLeanDeg;
  bool json = false;
  bool quiet = false;
};

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

const char* outcome_text(postprocess::Outcome o) {
  switch (o) {
    case postprocess::Outcome::kAlreadyProcessed:
      return "already post-processed: unchanged";
    case postprocess::Outcome::kChecked:
      return "checked only: unchanged";
    case postprocess::Outcome::kWritten:
      return "report written";
    case postprocess::Outcome::kCorrected:
      return "sparse infill corrected, report written";
    case postprocess::Outcome::kNoGain:
      return "correction discarded (no better): unchanged";
    case postprocess::Outcome::kRejected:
      return "rejected: unchanged";
  }
  return "";
}

void run(const PostprocessArgs& args, CommandContext& context) {
  Terminal terminal(detect_terminal(args.quiet));
  const std::filesystem::path gcode = args.gcode_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(gcode, ec)) {
    terminal.error(
        make_error(ErrorCode::kIo, "no such G-code file", gcode.string()),
        "give the path of the G-code to post-process (slicers pass it as the last argument)");
    context.exit_code = kExitInput;
    return;
  }
  postprocess::DesignSearch search{args.design_path, env("ROLYPOLY_DESIGN"),
                                   env("SLIC3R_PP_OUTPUT_NAME")};
  auto design_path = postprocess::find_design(gcode, search);
  if (!design_path) {
    terminal.error(design_path.error(),
                   "the design is the design.json rolypoly design wrote beside toy.3mf");
    context.exit_code = kExitInput;
    return;
  }
  auto design = verify::load_design(*design_path);
  if (!design) {
    terminal.error(design.error(), "give the design.json written by rolypoly design");
    context.exit_code = kExitInput;
    return;
  }
  postprocess::PostprocessOptions options;
  options.check_only = args.check_only;
  options.correct = !args.no_correct;
  options.verify.max_lean_deg = args.max_lean_deg;
  options.verify.filament_diameter_mm = args.filament_diameter_mm;
  if (!options.verify.filament_diameter_mm) {
    // PrusaSlicer's G-code names its filament; its environment does too.
    const std::string d = env("SLIC3R_FILAMENT_DIAMETER");
    char* end = nullptr;
    const double v = d.empty() ? 0.0 : std::strtod(d.c_str(), &end);
    if (v > 0 && v < 10 && end && (*end == '\0' || *end == ','))
      options.verify.filament_diameter_mm = v;
  }
  options.design_label = design_path->string();
  options.version = ROLYPOLY_VERSION;
  // A weight pocket's pause goes in first, so that the report covers it
  // (postprocess/weight_pause.h).
  auto result = postprocess::postprocess_with_weight_pause(
      gcode, design->record, options.check_only, [&](const std::filesystem::path& file) {
        return postprocess::postprocess_gcode(file, *design, options, terminal.progress());
      });
  terminal.finish_progress();
  if (!result) {
    const Error& e = result.error();
    terminal.error(e, "the G-code was left unchanged");
    context.exit_code =
        e.message.rfind(postprocess::kWriteFailure, 0) == 0 ? kExitOutput : kExitInput;
    return;
  }
  const postprocess::PostprocessResult& r = *result;
  if (const verify::VerifyReport* fr = r.final_report())
    for (const std::string& w : fr->extrusion.warnings) terminal.warning(w);
  for (const std::string& n : r.notes) terminal.info(n);
  if (args.json) {
    ordered_json j;
    j["gcode"] = gcode.string();
    j["design"] = design_path->string();
    j["outcome"] = outcome_text(r.outcome);
    j["rights_itself"] = r.rights_itself;
    j["verdict"] = r.verdict_line;
    ordered_json report = ordered_json::object();
    for (const auto& [k, v] : r.entries) report[k] = v;
    j["report"] = report;
    if (const verify::VerifyReport* fr = r.final_report()) {
      const design::ToyCheck& c = fr->check;
      j["mass_g"] = c.whole.mass_g;
      j["center_of_mass_mm"] = {c.whole.center_of_mass_mm.x(), c.whole.center_of_mass_mm.y(),
                                c.whole.center_of_mass_mm.z()};
      j["off_axis_mm"] = c.off_axis_mm;
      j["margin_mm"] = c.margin_mm;
      j["margin_ratio"] = c.margin_ratio;
      j["lean_deg"] = c.lean_deg;
      j["max_lean_deg"] = fr->verdict.max_lean_deg;
      j["verdict_kind"] = std::string(verify::to_string(fr->verdict.verdict));
      j["swing_amplitude_deg"] = c.amplitude_deg;
    }
    if (r.before) {
      j["before"] = {{"off_axis_mm", r.before->check.off_axis_mm},
                     {"center_of_mass_mm",
                      {r.before->check.whole.center_of_mass_mm.x(),
                       r.before->check.whole.center_of_mass_mm.y(),
                       r.before->check.whole.center_of_mass_mm.z()}},
                     {"mass_g", r.before->check.whole.mass_g}};
    }
    if (r.plan) {
      j["correction"] = {{"cells_changed", r.plan->cells_changed},
                         {"largest_change_percent", 100.0 * r.plan->largest_change},
                         {"material_change_g", r.plan->material_change_g},
                         {"height_limit_mm", r.height_limit_mm},
                         {"predicted_center_of_mass_mm",
                          {r.plan->predicted_com_mm.x(), r.plan->predicted_com_mm.y(),
                           r.plan->predicted_com_mm.z()}},
                         {"predicted_mass_g", r.plan->predicted_mass_g}};
    }
    if (!r.problem.empty()) j["problem"] = r.problem;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("rolypoly postprocess: {} ({})\n", gcode.string(), outcome_text(r.outcome));
    for (const auto& [k, v] : r.entries)
      if (k != "body_hash") fmt::print("  {:<15} {}\n", k, v);
  }
  if (!r.rights_itself) {
    const bool unchanged =
        r.outcome == postprocess::Outcome::kRejected || r.outcome == postprocess::Outcome::kNoGain;
    terminal.error(make_error(ErrorCode::kNotSelfRighting,
                              r.problem.empty() ? r.verdict_line : r.problem, gcode.string()),
                   unchanged ? "the G-code was left unchanged" : "");
    context.exit_code = kExitNotSelfRighting;
    return;
  }
  context.exit_code = kExitOk;
}

}  // namespace

void add_postprocess_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<PostprocessArgs>();
  auto* cmd = app.add_subcommand(
      "postprocess",
      "Slicer post-processing script: find the toy in the G-code and measure it, correct its "
      "sparse infill (±15 % at most) when the centre of mass misses the axis or sits too high, "
      "keep the correction only if the re-measured toy is better, write a report into the "
      "G-code header and replace the file atomically; exit 5, leaving the file unchanged, if the "
      "toy would not right itself or would lean more than --max-lean, exit 3 if the G-code does "
      "not print the design. PrusaSlicer/OrcaSlicer: Print Settings > Output options > "
      "Post-processing scripts");
  cmd->add_option("gcode", args->gcode_path,
                  "The G-code to check and edit in place (slicers pass it last)")
      ->required();
  cmd->add_option(
      "--design", args->design_path,
      "design.json or its folder (default: $ROLYPOLY_DESIGN, then design.json beside the G-code, "
      "then beside $SLIC3R_PP_OUTPUT_NAME)");
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "Filament diameter, mm (default: the G-code's, then $SLIC3R_FILAMENT_DIAMETER; "
                  "Cura's G-code without one: 2.85)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--check-only", args->check_only, "Report on stdout, never edit the file");
  cmd->add_flag("--no-correct", args->no_correct,
                "Write the report but never change the extrusion");
  cmd->add_option("--max-lean", args->max_lean_deg,
                  "Reject (exit 5, file unchanged) a toy that rights itself but rests leaning "
                  "more than this, degrees")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print the report as JSON on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar or notes on stderr");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace rolypoly::cli
