#pragma once
// Tolerance to print and assembly error (docs/design.md, "Checks of the whole toy"): a
// Monte-Carlo over the errors of the printed toy, each sample a perturbed toy whose balance
// is judged on the paraboloid in closed form (paper §3.1–3.2): it rights itself when its
// centre of mass is below the righting point 1/(2a) and the rest lean that its sideways
// offset x0 causes (normal at the contact through C: 2a²ρ³ + (1 − 2a c_M)ρ = x0, lean
// atan(2aρ) ≈ x0 / (R − c_M)) stays within the limit and on the dome.

#include <cstdint>
#include <string>
#include <vector>

#include "design/design_toy.h"

namespace rolypoly::analysis {

struct ToleranceSettings {
  int samples = 1000;
  std::uint64_t seed = 3;  // fixed: the same design gives the same figures
  // All uniform in ±value.
  double infill_level_error = 0.03;    // relative error of each density level's real fraction
  double infill_cell_error = 0.03;     // and of each region on top (uneven extrusion)
  double density_error = 0.03;         // material density, U and L independently (two prints)
  double glue_offset_mm = 0.3;         // U glued off the axis, uniform over the disc
  double base_curvature_error = 0.01;  // relative error of a
  double base_radius_error_mm = 0.1;   // of r
  double lean_limit_deg = 5.0;         // resting leaning more than this does not count
  double max_contact_tilt_deg = 90.0;  // lean past this (the dome's edge or U) does not either
  double required_probability = 0.95;
};

// What the Monte-Carlo varies, taken from a design.
struct ToleranceModel {
  design::BaseShape base;
  double upper_mass_g = 0.0;
  Vec3 upper_first_g_mm = Vec3::Zero();  // ∫ p dm of U (toy frame)
  double base_mass_g = 0.0;
  Vec3 base_first_g_mm = Vec3::Zero();
  double base_solid_volume_mm3 = 0.0;  // of the paraboloid in closed form (the rest is the peg)
  double base_density_g_mm3 = 0.0;     // L's plastic (the base shape's error changes its mass)
  double upper_density_g_mm3 = 0.0;    // U's (its cells' infill)
  struct Cell {
    Vec3 centre_mm;
    double infill_mass_g;  // ρ φ V of its sparse infill
    int level;
  };
  std::vector<Cell> cells;
  int levels = 0;
};

// Cells' infill volumes are taken as their level's volume shared evenly, at the cell
// centres (design.json keeps no per-cell moments): right for the vertical, approximate for
// the sideways effect of uneven extrusion.
ToleranceModel tolerance_model(const design::Design& design);

struct ToleranceOutcome {
  double probability = 0.0;    // that it rights itself
  double mean_lean_deg = 0.0;  // over the samples that stay upright-stable
  double p95_lean_deg = 0.0;
  double max_lean_deg = 0.0;
  int stable = 0;  // c_M below 1/(2a)
};

struct ToleranceResult {
  int samples = 0;
  std::uint64_t seed = 0;
  ToleranceOutcome all;
  // Each error alone, to say which one matters.
  ToleranceOutcome infill_only, density_only, glue_only, base_only;
  std::vector<double> lean_deg;  // per sample (90 where it does not stay upright-stable)
  double nominal_lean_deg = 0.0;
  bool flagged = false;        // probability < required
  double margin_needed = 0.0;  // 2a·c_M that would reach the required probability (0: none)
  double glue_offset_needed_mm = 0.0;  // glue accuracy that would, with the rest as is
  std::string advice;                  // what would raise the probability, when flagged
};

ToleranceResult analyse_tolerance(const ToleranceModel& model,
                                  const ToleranceSettings& settings = {});

}  // namespace rolypoly::analysis
