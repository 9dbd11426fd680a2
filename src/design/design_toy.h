#pragma once
// The design core: U on a paraboloid base L, the base's (a, r) (Phase 2, eq. 23) and the
// infill fraction of every region of U (Phase 1, an LP), alternated until neither changes,
// then verified from the actual meshes.

#include <string>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "design/base_shape.h"
#include "design/fit_base.h"
#include "design/toy_check.h"
#include "design/upper_part.h"
#include "design/weight_pocket.h"
#include "mass/grid.h"
#include "mesh/triangle_mesh.h"
#include "print_model/profiles.h"

namespace rolypoly::design {

struct DesignSettings {
  // U's material (--material, --upper-material), and L's unless base_material is set
  // (--base-material): U and L print separately, so each can use its own filament.
  print_model::Material material;
  std::optional<print_model::Material> base_material;
  print_model::PrintProfile print;
  print_model::PrinterProfile printer;
  print_model::DensityProfile density;
  BaseWeights weights;
  double min_infill_percent = 10.0;  // nominal
  double max_infill_percent = 100.0;
  double margin = 0.9;      // 2a·c_M ≤ margin
  double cell_mm = 0.0;     // region grid cell; 0: from the toy's size
  double lattice_mm = 0.0;  // cells are a whole number of these; 0: the layer height
  int max_rounds = 30;
  // Bounds on the work, checked before it starts (README "Limits on untrusted input"): the
  // layers U prints in, the 3D-shell model's lattice and the region grid over U's bounding box.
  double max_layers = 5000;
  double max_lattice_points = 1.5e8;  // the 3D-shell model's (CuraEngine designs)
  double max_grid_cells = 2e6;
  std::optional<WeightSpec> weight;  // a weight in a pocket of L (--weight-pocket)

  const print_model::Material& upper_material() const { return material; }
  const print_model::Material& lower_material() const {
    return base_material ? *base_material : material;
  }
  // The mass model's densities of each part (print_model::Material::printed_density_g_cm3).
  double upper_density_g_cm3() const { return upper_material().printed_density_g_cm3(); }
  double base_density_g_cm3() const { return lower_material().printed_density_g_cm3(); }
};

struct InfillLevel {
  double fraction = 0.0;           // real volume fraction
  double nominal_percent = 0.0;    // the slicer setting that gives it (density profile)
  std::vector<std::size_t> cells;  // grid indices
  double infill_volume_mm3 = 0.0;  // sparse-infill volume of U in these cells
  double anchor_mm3 = 0.0;         // the anchors' share beyond the cube's (RegionRecord)
  mesh::TriangleMesh region;       // union of the cells, closed, toy frame
};

struct Design {
  BaseShape base;
  BaseFit base_fit;
  PreparedUpper upper;                // U in its own frame (interface z = 0)
  Vec2 shift_mm = Vec2::Zero();       // U moved on L so the centre of mass meets the axis
  mesh::TriangleMesh upper_toy;       // U with its socket, toy frame
  mesh::TriangleMesh base_toy;        // L with its peg, toy frame
  mass::Grid grid;                    // U's region grid, toy frame
  std::vector<double> cell_fraction;  // per grid cell (0 where U has no infill)
  std::vector<InfillLevel> levels;    // distinct densities, lowest first
  double shell_volume_mm3 = 0.0;      // U's solid shell (perimeters, skins)
  double infill_volume_mm3 = 0.0;     // U's sparse-infill volume (all regions)
  double upper_volume_mm3 = 0.0;
  double base_volume_mm3 = 0.0;
  double lattice_mm = 0.0;
  std::string shell_rules;             // whose rules the layer model used ("prusa-slicer")
  std::optional<WeightPocket> pocket;  // the weight's cavity in L, placed for `base`
  int rounds = 0;                      // Phase 1 / Phase 2 alternations
  double upper_density_g_cm3 = 0.0;    // the densities the mass model used (printed)
  double base_density_g_cm3 = 0.0;
  ToyCheck check;
  std::vector<std::string> notes;
};

// U's regions as the slicer will print them (upper_print_model.h), in U's frame (interface
// z = 0): the region grid, what the slicer lays where U is all solid, and the sparse-infill
// volume of each grid cell that has any. The first and largest part of design_toy's work; it
// depends on U, the print profile, the density profile's slicer and anchors and the cell and
// lattice sizes only, so designs of one U that differ in anything else (the margin limit, the
// weights, the materials) share it (design_for_print, --base-material auto).
struct UpperModel {
  mass::Grid grid;
  double lattice_mm = 0.0;
  mass::Moments solid;
  std::vector<std::size_t> cells;  // grid index of each region
  // Sparse-infill volume moments of each region, less its anchors' share (what a fraction
  // scales), and that share: the region lays fraction × infill + anchor (docs/layer_model.md).
  std::vector<mass::Moments> infill;
  std::vector<double> anchor_mm3;
  mass::Moments infill_total;
  mass::Moments shell() const { return solid - infill_total; }
  // What it was made from (models_upper_for).
  DesignSettings made_for;
  std::size_t upper_triangles = 0;
};

// Preconditions: upper.mesh is a closed solid; settings profiles are valid.
// Fails with kLimit, before any work, when the layers or the grid would exceed the settings'
// bounds (a model in the wrong units).
Result<UpperModel> model_upper(const PreparedUpper& upper, const DesignSettings& settings,
                               const ProgressFn& progress = {});

// Whether `model` is what model_upper gives for `settings` (the same print profile, density
// profile's slicer, cell and lattice sizes and work bounds) and U (the same size and count of
// triangles: a check, not a proof, that U is the one it was made from).
bool models_upper_for(const UpperModel& model, const DesignSettings& settings,
                      const PreparedUpper& upper);

// Preconditions: upper.mesh is a closed solid; settings profiles are valid.
// Fails as model_upper does; with kInfeasible when no base meets the constraints, or L
// cannot hold the weight (message says what to change). With a weight, both phases and the check
// count it and the plastic its cavity removes; base_toy has the cavity.
Result<Design> design_toy(const PreparedUpper& upper, const DesignSettings& settings,
                          const ProgressFn& progress = {});
// The same with U's model made already. Precondition: models_upper_for(model, settings, upper).
Result<Design> design_toy(const PreparedUpper& upper, const DesignSettings& settings,
                          const UpperModel& model, const ProgressFn& progress = {});

// The note on U's shift on the base, "" for none. design_toy adds it; whatever moves U
// again (the slicer fit) calls update_shift_note, so the notes always give d.shift_mm.
std::string shift_note(const Vec2& shift_mm);
void update_shift_note(Design& design);

// The boundary of a union of grid cells as a closed mesh.
mesh::TriangleMesh cells_mesh(const mass::Grid& grid, const std::vector<std::size_t>& cells);

}  // namespace rolypoly::design
