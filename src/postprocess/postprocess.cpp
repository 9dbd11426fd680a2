#include "postprocess/postprocess.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/atomic_file.h"
#include "gcode/line_reader.h"
#include "postprocess/e_word.h"
#include "sparse_moves.h"
#include "upper_cells.h"

namespace rolypoly::postprocess {
namespace {

constexpr double kInch = 25.4;

double filament_area_mm2(const verify::VerifyReport& r) {
  const double d = r.extrusion.filament_diameter_mm;
  return d > 0 ? std::numbers::pi * d * d / 4.0 : 0.0;
}

// The moments the correction aims with (g, g·mm, toy frame): the toy's mass and height, and
// sideways U's moment with L's only when L's turn is known (a solid of revolution is glued at
// any turn: U alone can be brought onto the axis).
mass::Moments toy_moments_g(const verify::VerifyReport& r) {
  const design::ToyCheck& c = r.check;
  mass::Moments m;
  m.zeroth = c.whole.mass_g;
  m.first = c.whole.mass_g * c.whole.center_of_mass_mm;
  Vec2 sideways = c.upper.mass_g * c.upper.center_of_mass_mm.head<2>();
  if (r.base.fit.yaw_observed) sideways += c.base.mass_g * c.base.center_of_mass_mm.head<2>();
  m.first.head<2>() = sideways;
  return m;
}

// Per-cell sums of share × move moments (toy frame) over U's sparse infill.
Result<std::vector<CellDeposit>> measure_cells(const std::filesystem::path& gcode,
                                               const UpperCells& cells, double area_mm2,
                                               const ProgressFn& progress) {
  std::vector<CellDeposit> out(static_cast<std::size_t>(cells.cell_count()));
  Status s = scan_sparse_moves(
      gcode, cells, area_mm2,
      [&](const ScanLine& line) {
        if (!line.move) return ok_status();
        for (const auto& [cell, share] : line.move->cells) {
          if (cell < 0) continue;
          CellDeposit& d = out[static_cast<std::size_t>(cell)];
          d.volume_mm3 += share * line.move->volume_mm3;
          d.first_mm4 += share * line.move->volume_mm3 * line.move->centroid_toy_mm;
        }
        return ok_status();
      },
      progress);
  if (!s.ok()) return s.error();
  return out;
}

double e_value(std::string_view line, const NumberSpan& span) {
  return std::strtod(std::string(line.substr(span.begin, span.end - span.begin)).c_str(), nullptr);
}

// Writes `gcode` with the plan's scales applied into `out`, old blocks dropped. E words of
// sparse moves are scaled; with absolute E every later E word is shifted by what the
// scaled moves added (G92 E resets that), since the firmware's E position moved with them.
Status write_corrected(const std::filesystem::path& gcode, const UpperCells& cells, double area_mm2,
                       const std::vector<double>& scale, AtomicFile& out, BodyHash& hash,
                       const ProgressFn& progress) {
  BlockTracker tracker;
  double offset = 0.0;  // E word units
  std::string edited;
  return scan_sparse_moves(
      gcode, cells, area_mm2,
      [&](const ScanLine& line) -> Status {
        if (tracker.classify(line.text) == BlockTracker::Kind::kOldBlock) return ok_status();
        std::string_view text = line.text;
        if (line.resets_e) {
          offset = 0.0;
        } else if (line.move) {
          double s = 0.0;
          for (const auto& [cell, share] : line.move->cells)
            s += share * (cell < 0 ? 1.0 : scale[static_cast<std::size_t>(cell)]);
          const std::optional<NumberSpan> span = find_e_value(text);
          if (span && (std::abs(s - 1.0) > 1e-9 || (!line.e_relative && offset != 0.0))) {
            const double word = e_value(text, *span);
            const double delta =
                line.e_relative ? word : line.move->e / (line.inches ? kInch : 1.0);
            const double added = (s - 1.0) * delta;
            edited = with_e_value(text, *span, line.e_relative ? word * s : word + offset + added);
            offset += added;
            text = edited;
          }
        } else if (line.motion_with_e && !line.e_relative && offset != 0.0) {
          if (const std::optional<NumberSpan> span = find_e_value(text)) {
            const double word = e_value(text, *span);
            edited = with_e_value(text, *span, word + offset);
            text = edited;
          }
        }
        hash.add_line(text);
        if (Status w = out.write(text); !w.ok()) return w;
        return out.write("\n");
      },
      progress);
}

// Copies `source` into `out` with `block` placed after the leading comments and any old
// block dropped.
Status write_with_block(const std::filesystem::path& source, const std::string& block,
                        AtomicFile& out) {
  BlockTracker tracker;
  bool placed = false;
  Status s =
      gcode::read_lines(source, gcode::LineLimits{}, [&](std::string_view line, std::size_t) {
        const BlockTracker::Kind kind = tracker.classify(line);
        if (kind == BlockTracker::Kind::kOldBlock) return ok_status();
        if (kind == BlockTracker::Kind::kBody && !placed) {
          placed = true;
          if (Status w = out.write(block); !w.ok()) return w;
        }
        if (Status w = out.write(line); !w.ok()) return w;
        return out.write("\n");
      });
  if (!s.ok()) return s;
  if (!placed) return out.write(block);
  return ok_status();
}

std::string vec_text(const Vec3& v) {
  return fmt::format("({:.2f}, {:.2f}, {:.2f}) mm", v.x(), v.y(), v.z());
}

ReportEntries report_entries(const verify::VerifyReport& r, const verify::Design& design,
                             const PostprocessOptions& options, const std::string& correction) {
  const design::ToyCheck& c = r.check;
  const record::DesignRecord& rec = design.record;
  const double designed = rec.result.check.upper.mass_g + rec.result.check.base.mass_g;
  return {
      {"verdict", r.verdict.line()},
      {"design", options.design_label},
      {"design_hash", design.hash},
      {"slicer", r.extrusion.slicer.empty() ? "unknown" : r.extrusion.slicer},
      {"found",
       fmt::format("U at ({:.2f}, {:.2f}) mm turned {:.1f}°, L at ({:.2f}, {:.2f}) mm; "
                   "outer walls {:.3f} / {:.3f} mm rms from the meshes",
                   r.upper_to_plate.translation_mm.x(), r.upper_to_plate.translation_mm.y(),
                   r.upper.fit.yaw_deg, r.base_to_plate.translation_mm.x(),
                   r.base_to_plate.translation_mm.y(), r.upper.fit.rms_mm, r.base.fit.rms_mm)},
      {"mass", fmt::format("{:.2f} g (designed {:.2f} g)", c.whole.mass_g, designed)},
      {"centre_of_mass", fmt::format("{} (designed {})", vec_text(c.whole.center_of_mass_mm),
                                     vec_text(rec.result.check.whole.center_of_mass_mm))},
      {"off_axis", fmt::format("{:.3f} mm", c.off_axis_mm)},
      {"margin", fmt::format("{:.2f} mm (2a·c_M = {:.3f}, design limit {:.3f})", c.margin_mm,
                             c.margin_ratio, rec.settings.margin_limit)},
      {"lean", fmt::format("{:.2f} degrees", c.lean_deg)},
      {"amplitude", fmt::format("{:.2f} degrees", c.amplitude_deg)},
      {"correction", correction},
  };
}

// Not writable for us, or marked read-only for everyone (root may write anyway; the mark
// still says the user wants the file kept).
bool writable(const std::filesystem::path& p) {
  struct stat st {};
  return ::access(p.c_str(), W_OK) == 0 && ::stat(p.c_str(), &st) == 0 && (st.st_mode & 0222) != 0;
}

Error write_failure(Error e) {
  e.message = std::string(kWriteFailure) + e.message;
  return e;
}

}  // namespace

Result<PostprocessResult> postprocess_gcode(const std::filesystem::path& gcode,
                                            const verify::Design& design,
                                            const PostprocessOptions& options,
                                            const ProgressFn& progress) {
  const record::DesignRecord& rec = design.record;
  PostprocessResult result;
  Result<BlockScan> scan = scan_block(gcode);
  if (!scan) return scan.error();
  if (scan->entries) {
    const std::optional<std::string> stored = entry(*scan->entries, "body_hash");
    const std::optional<std::string> stored_design = entry(*scan->entries, "design_hash");
    if (stored && *stored == BodyHash::text(scan->body_hash)) {
      if (stored_design && !design.hash.empty() && *stored_design != design.hash)
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("this G-code was post-processed for another design (its "
                                      "report names design {}, this design is {}): slice this "
                                      "design's toy.3mf again",
                                      *stored_design, design.hash),
                          gcode.string());
      result.outcome = Outcome::kAlreadyProcessed;
      result.entries = *scan->entries;
      const std::optional<std::string> verdict = entry(result.entries, "verdict");
      result.verdict_line = verdict.value_or("");
      // Judged again against this run's allowed lean: the block only stores the lean.
      const std::optional<std::string> lean = entry(result.entries, "lean");
      const double lean_deg = lean ? std::strtod(lean->c_str(), nullptr) : 90.0;
      result.rights_itself = verdict && verdict->rfind("rights itself", 0) == 0 &&
                             lean_deg <= options.verify.max_lean_deg;
      if (verdict && verdict->rfind("rights itself", 0) == 0 && !result.rights_itself)
        result.problem = fmt::format(
            "the printed toy rights itself but leans {:.2f}° at rest, more than --max-lean "
            "{:.2f}° (measured when the report was written)",
            lean_deg, options.verify.max_lean_deg);
      return result;
    }
    result.notes.push_back(
        "the file has an older rolypoly report that no longer matches it: measured again");
  }
  if (!options.check_only && !writable(gcode))
    return make_error(
        ErrorCode::kIo,
        std::string(kWriteFailure) + "it is read-only (use --check-only to only report)",
        gcode.string());

  auto before = verify::verify_print(gcode, design, options.verify, progress);
  if (!before) return before.error();
  result.before = std::move(*before);
  const verify::VerifyReport& b = *result.before;
  const double a = rec.base.shape.a_per_mm;
  result.height_limit_mm =
      std::min(rec.result.check.whole.center_of_mass_mm.z() + options.height_allowance_mm,
               rec.settings.margin_limit / (2.0 * a));
  const double z = b.check.whole.center_of_mass_mm.z();
  const bool needs = b.check.off_axis_mm > options.off_axis_trigger_mm ||
                     z > result.height_limit_mm || !b.check.rights_itself();

  const UpperCells cells(rec, b.upper_to_plate, b.base_to_plate);
  const double area = filament_area_mm2(b);
  std::string correction = "none needed";
  std::optional<AtomicFile> corrected;
  BodyHash corrected_hash;  // of the corrected file, hashed as it is written
  if (needs && !options.correct) correction = "needed but not allowed (--no-correct)";
  if (needs && options.correct) {
    auto deposits = measure_cells(gcode, cells, area, progress);
    if (!deposits) return deposits.error();
    CorrectionGoal goal;
    goal.max_change = options.max_change;
    goal.max_height_mm = result.height_limit_mm;
    auto plan = plan_correction(toy_moments_g(b), *deposits,
                                rec.settings.material.density_g_cm3 / 1000.0, goal);
    if (!plan) return plan.error();
    result.plan = std::move(*plan);
    const CorrectionPlan& p = *result.plan;
    if (p.cells_changed == 0) {
      correction = "needed, but no sparse infill of U can move the centre of mass";
    } else {
      double lo = 1.0, hi = 1.0;
      for (double sc : p.scale) lo = std::min(lo, sc), hi = std::max(hi, sc);
      correction = fmt::format(
          "sparse infill of {} design cells scaled by {:.3f} to {:.3f} ({:+.2f} g); before: off "
          "axis {:.3f} mm, centre of mass height {:.2f} mm (limit {:.2f} mm)",
          p.cells_changed, lo, hi, p.material_change_g, b.check.off_axis_mm, z,
          result.height_limit_mm);
      if (!options.check_only) {
        auto temp = AtomicFile::create(gcode);
        if (!temp) return write_failure(temp.error());
        corrected.emplace(std::move(*temp));
        Status w =
            write_corrected(gcode, cells, area, p.scale, *corrected, corrected_hash, progress);
        if (!w.ok()) return w.error().code == ErrorCode::kIo ? write_failure(w.error()) : w.error();
        if (Status f = corrected->flush(); !f.ok()) return write_failure(f.error());
        // Measured again by the same attribution, with the parts where they were found.
        verify::VerifyOptions again = options.verify;
        again.registration = std::pair{b.upper.fit, b.base.fit};
        auto after = verify::verify_print(corrected->temp_path(), design, again, progress);
        if (!after) return after.error();
        // Never worse: kept only if closer to the axis (or lower) and neither further off nor
        // higher.
        const design::ToyCheck& ca = after->check;
        const double off0 = b.check.off_axis_mm, off1 = ca.off_axis_mm;
        const double z1 = ca.whole.center_of_mass_mm.z();
        const bool no_worse = off1 <= off0 + 1e-4 && z1 <= z + 1e-3;
        const bool better = off1 < off0 - 1e-4 || z1 < z - 1e-3;
        if (no_worse && better) {
          result.after = std::move(*after);
        } else {
          result.outcome = Outcome::kNoGain;
          correction = fmt::format(
              "discarded: it would have left the toy {:.3f} mm off the axis (before {:.3f} mm) "
              "with its centre of mass {:.2f} mm high (before {:.2f} mm); not better, so the "
              "G-code is left as the slicer wrote it",
              off1, off0, z1, z);
          result.notes.push_back("the correction was " + correction);
          corrected.reset();
        }
      }
    }
  }

  const verify::VerifyReport& final_report = *result.final_report();
  const verify::VerdictSummary& v = final_report.verdict;
  result.verdict_line = v.line();
  result.rights_itself = v.verdict == verify::Verdict::kRightsItself;
  const design::ToyCheck& c = final_report.check;
  if (v.verdict == verify::Verdict::kFalls) {
    result.problem = fmt::format(
        "the printed toy would not right itself ({}): its centre of mass is {:.2f} mm high, "
        "{:.2f} mm above the righting point {:.2f} mm{}. Re-design with a flatter base "
        "(rolypoly design --margin {:.2f}) or slice with the print profile the design assumed "
        "(perimeters, top/bottom layers, infill pattern)",
        v.line(), c.whole.center_of_mass_mm.z(), -c.margin_mm, c.righting_height_mm,
        options.correct ? ", even with the sparse infill corrected by up to ±15 %" : "",
        std::max(0.5, rec.settings.margin_limit - 0.1));
  } else if (v.verdict == verify::Verdict::kLeans) {
    result.problem = fmt::format(
        "the printed toy {}{}. Slice with the settings the design assumed, or let rolypoly "
        "design --slicer fit the infill to this slicer (or allow more with --max-lean)",
        v.line(),
        options.correct ? ", even after correcting the sparse infill by up to ±15 %" : "");
  }
  result.entries = report_entries(final_report, design, options, correction);
  if (options.check_only) {
    result.outcome = Outcome::kChecked;
    return result;
  }
  if (result.outcome == Outcome::kNoGain) return result;  // the slicer's file, byte for byte
  if (!result.rights_itself) {
    result.outcome = Outcome::kRejected;
    return result;  // `corrected` is discarded: the slicer's file stays as it was
  }

  // The body hash of what the final file holds outside the block: the corrected file's,
  // hashed while it was written, or the slicer's, hashed by the first scan.
  const std::filesystem::path source = corrected ? corrected->temp_path() : gcode;
  result.entries.emplace_back("body_hash",
                              BodyHash::text(corrected ? corrected_hash.value() : scan->body_hash));
  auto final_file = AtomicFile::create(gcode);
  if (!final_file) return write_failure(final_file.error());
  if (Status w =
          write_with_block(source, format_block(result.entries, options.version), *final_file);
      !w.ok())
    return write_failure(w.error());
  if (Status cm = final_file->commit(); !cm.ok()) return write_failure(cm.error());
  result.outcome = corrected ? Outcome::kCorrected : Outcome::kWritten;
  return result;
}

}  // namespace rolypoly::postprocess
