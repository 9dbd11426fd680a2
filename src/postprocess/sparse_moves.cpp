#include "sparse_moves.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gcode/features.h"
#include "gcode/gcode_line.h"
#include "gcode/interpreter.h"
#include "gcode/line_reader.h"

namespace rolypoly::postprocess {
namespace {

constexpr double kSampleStepMm = 0.5;

struct Piece {
  Vec3 from, to;
  double e;
  bool volumetric;
};

// Collects the deposits of the line being fed.
class LinePieces final : public gcode::ExtrusionSink {
 public:
  void deposit(const Vec3& from, const Vec3& to, double e, bool volumetric) override {
    pieces.push_back({from, to, e, volumetric});
  }
  std::vector<Piece> pieces;
};

}  // namespace

Status scan_sparse_moves(const std::filesystem::path& path, const UpperCells& cells,
                         double filament_area_mm2, const ScanFn& on_line,
                         const ProgressFn& progress) {
  LinePieces sink;
  gcode::Interpreter interpreter(sink);
  std::uint64_t labels_version = ~std::uint64_t{0};
  bool sparse = false;
  SparseMove move;
  std::vector<int> samples;
  auto status = gcode::read_lines(
      path, gcode::LineLimits{},
      [&](std::string_view text, std::size_t line_no) -> Status {
        ScanLine line;
        line.text = text;
        line.number = line_no;
        line.e_relative = interpreter.e_relative();
        line.inches = interpreter.inches();
        sink.pieces.clear();
        Status fed = interpreter.feed(text);
        if (!fed.ok()) {
          Error e = fed.error();
          e.where = fmt::format("{}:{}", path.string(), line_no);
          return e;
        }
        if (interpreter.labels_version() != labels_version) {
          labels_version = interpreter.labels_version();
          sparse =
              gcode::classify_feature(interpreter.feature()) == gcode::FeatureClass::kSparseInfill;
        }
        if (!sink.pieces.empty() && sparse) {
          move.e = 0.0;
          move.volume_mm3 = 0.0;
          move.centroid_toy_mm = Vec3::Zero();
          move.cells.clear();
          samples.clear();
          for (const Piece& p : sink.pieces) {
            const double v = p.volumetric ? p.e : p.e * filament_area_mm2;
            move.e += p.e;
            move.volume_mm3 += v;
            move.centroid_toy_mm += v * cells.to_toy(0.5 * (p.from + p.to));
            const double len = (p.to - p.from).norm();
            const int n = std::clamp(static_cast<int>(std::ceil(len / kSampleStepMm)), 1, 100000);
            for (int k = 0; k < n; ++k)
              samples.push_back(cells.cell_of(p.from + (p.to - p.from) * ((k + 0.5) / n)));
          }
          bool any = false;
          for (int c : samples) any = any || c >= 0;
          if (any && move.volume_mm3 > 0) {
            move.centroid_toy_mm /= move.volume_mm3;
            std::sort(samples.begin(), samples.end());
            const double share = 1.0 / static_cast<double>(samples.size());
            for (std::size_t i = 0; i < samples.size();) {
              std::size_t j = i;
              while (j < samples.size() && samples[j] == samples[i]) ++j;
              move.cells.emplace_back(samples[i], share * static_cast<double>(j - i));
              i = j;
            }
            line.move = &move;
          }
        }
        if (!line.move) {
          const gcode::GcodeLine g = gcode::parse_gcode_line(text);
          line.resets_e = g.is('G', 92) && g.has('E');
          line.motion_with_e = g.kind == gcode::LineKind::kCommand && g.letter == 'G' &&
                               g.number >= 0 && g.number <= 3 && g.has_value('E');
        }
        return on_line(line);
      },
      progress);
  return status;
}

}  // namespace rolypoly::postprocess
