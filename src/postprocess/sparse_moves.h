#pragma once
// One pass over a G-code file that tells, line by line, which lines print U's sparse infill
// in a correctable design cell, how much they deposit and in which cells. The measurement
// that plans a correction and the rewrite that applies it both use this pass, so they
// agree on every move.
//
// A move's share of a cell is the share of its path that lies there (sampled every
// 0.5 mm). Scaling a move by Σ share·s_c, s_c the scale of cell c, changes the deposit's
// moments by Σ_c (s_c − 1)·share_c·(moments of the whole move): linear in the s_c, so the
// correction can be planned exactly from per-cell sums of share × move moments.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string_view>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "core/vec.h"
#include "upper_cells.h"

namespace rolypoly::postprocess {

struct SparseMove {
  double e = 0.0;  // E the line deposits, mm of filament (or mm³ when volumetric)
  double volume_mm3 = 0.0;
  Vec3 centroid_toy_mm = Vec3::Zero();
  std::vector<std::pair<int, double>> cells;  // (cell or −1 for none, share); shares sum to 1
};

struct ScanLine {
  std::string_view text;  // without its terminator
  std::size_t number = 0;
  bool e_relative = false;           // the E mode this line is read in
  bool inches = false;               // G20 in force
  bool resets_e = false;             // G92 with E
  bool motion_with_e = false;        // G0/G1/G2/G3 with an E word (not set for `move` lines)
  const SparseMove* move = nullptr;  // set for U's sparse infill touching a correctable cell
};
using ScanFn = std::function<Status(const ScanLine&)>;

// `filament_area_mm2` converts linear E to volume (the measurement's filament diameter).
// Errors: those of reading and interpreting the file, with its name and line; or what
// on_line returns.
Status scan_sparse_moves(const std::filesystem::path& path, const UpperCells& cells,
                         double filament_area_mm2, const ScanFn& on_line,
                         const ProgressFn& progress = {});

}  // namespace rolypoly::postprocess
