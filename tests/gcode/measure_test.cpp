// The interpreter's conventions one by one, on tiny hand-written files with hand-computed
// volumes and centres. The filament diameter is chosen so that its cross-section is 1 mm²:
// then every deposited volume equals its E.

#include "gcode/measure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "gcode/interpreter.h"
#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kUnitAreaDiameter = std::sqrt(4.0 / kPi);  // π d²/4 = 1 mm²

ExtrusionReport measured(const std::string& text, ReadOptions options = {}) {
  if (!options.filament_diameter_mm) options.filament_diameter_mm = kUnitAreaDiameter;
  auto r = measure_gcode_text(text, options, "test.gcode");
  EXPECT_TRUE(r.ok()) << (r.ok() ? std::string() : r.error().describe());
  return r.ok() ? *r : ExtrusionReport{};
}

// Model material of a file whose extrusion is all labelled as a perimeter.
FeatureTotals model_of(const std::string& moves, ReadOptions options = {}) {
  return measured(";TYPE:Perimeter\n" + moves, options).model_total;
}

Error failure(const std::string& text, ReadOptions options = {}) {
  if (!options.filament_diameter_mm) options.filament_diameter_mm = kUnitAreaDiameter;
  auto r = measure_gcode_text(text, options, "bad.gcode");
  EXPECT_FALSE(r.ok());
  return r.ok() ? Error{} : r.error();
}

void expect_vec(const Vec3& got, const Vec3& want, double tol) {
  EXPECT_NEAR(got.x(), want.x(), tol);
  EXPECT_NEAR(got.y(), want.y(), tol);
  EXPECT_NEAR(got.z(), want.z(), tol);
}

TEST(GcodeConventions, AbsoluteEDepositsTheDifference) {
  const FeatureTotals t = model_of("G90\nM82\nG1 X0 Y0\nG1 X10 E2\nG1 X10 Y10 E5\n");
  EXPECT_NEAR(t.volume.zeroth, 5.0, 1e-12);
  // 2 mm³ centred at (5, 0) and 3 mm³ at (10, 5).
  expect_vec(t.volume.centroid(), Vec3(8, 3, 0), 1e-12);
  EXPECT_NEAR(t.path_mm, 20.0, 1e-12);
  EXPECT_EQ(t.moves, 2u);
}

TEST(GcodeConventions, RelativeEAddsEachValue) {
  const FeatureTotals t = model_of("M83\nG1 X10 E2\nG1 Y10 E3\n");
  EXPECT_NEAR(t.volume.zeroth, 5.0, 1e-12);
}

TEST(GcodeConventions, G92ResetsE) {
  const FeatureTotals t = model_of("M82\nG1 X10 E2\nG92 E0\nG1 X20 E1\nG92 E5\nG1 X30 E5.5\n");
  EXPECT_NEAR(t.volume.zeroth, 3.5, 1e-12);
}

TEST(GcodeConventions, G91MakesEVeryRelativeAndG90Absolute) {
  // G91 sets XYZ and E relative (Marlin).
  ExtrusionReport r = measured(";TYPE:Perimeter\nM82\nG91\nG1 X10 E2\nG1 X10 E2\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 4.0, 1e-12);
  EXPECT_NEAR(r.model_max.x(), 20.0, 1e-12);
  // G90 after M83 makes E absolute again; a later M82/M83 wins over G90/G91.
  EXPECT_NEAR(model_of("M83\nG90\nG1 X10 E2\nG1 X20 E3\n").volume.zeroth, 3.0, 1e-12);
  r = measured(";TYPE:Perimeter\nG91\nM82\nG1 X10 E2\nG1 X10 E3\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 3.0, 1e-12);
  EXPECT_NEAR(r.model_max.x(), 20.0, 1e-12);
}

TEST(GcodeConventions, G92OnAxesDoesNotMoveThePrint) {
  const FeatureTotals t = model_of("G1 X10 Y10\nG92 X0 Y0\nG1 X10 E1\n");
  expect_vec(t.volume.centroid(), Vec3(15, 10, 0), 1e-12);
}

TEST(GcodeConventions, ALetterWithoutValueDoesNotMove) {
  // As in Marlin: "G1 X" leaves X alone.
  const ExtrusionReport r = measured(";TYPE:Perimeter\nG1 X10 E1\nG1 X Y5 E2\nG1 E\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.0, 1e-12);
  expect_vec(r.model_total.volume.centroid(), Vec3(7.5, 1.25, 0), 1e-12);
}

TEST(GcodeConventions, G28HomesToZero) {
  const FeatureTotals t = model_of("G1 X50 Y50\nG92 X0\nG28\nG1 X10 E1\n");
  expect_vec(t.volume.centroid(), Vec3(5, 0, 0), 1e-12);
}

TEST(GcodeConventions, FirmwareRetractionDepositsNothing) {
  const ExtrusionReport r =
      measured(";TYPE:Perimeter\nG1 X10 E1\nG10\nG1 X20\nG11\nG1 X30 E2\nG10 P0 S200\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.0, 1e-12);
  EXPECT_EQ(r.non_depositing.firmware_retracts, 1u);
  EXPECT_EQ(r.non_depositing.firmware_unretracts, 1u);
}

TEST(GcodeConventions, WipesRetractionsAndTheirRefillsAreNotDeposits) {
  // 0.5 wiped and 1.5 retracted are refilled by the next 2; the 0.25 pushed out beyond that
  // without travel is a blob, deposited where the nozzle is.
  const ExtrusionReport r = measured(
      ";TYPE:Perimeter\nM83\nG1 X10 E1\nG1 X15 E-0.5\nG1 E-1.5\nG1 E2\nG1 Z1 E0.25\n"
      "G1 X20 E1\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.25, 1e-12);
  EXPECT_NEAR(r.non_depositing.wiped_mm, 0.5, 1e-12);
  EXPECT_NEAR(r.non_depositing.retracted_mm, 1.5, 1e-12);
  EXPECT_NEAR(r.non_depositing.primed_mm, 2.0, 1e-12);
  EXPECT_NEAR(r.non_depositing.blobbed_mm, 0.25, 1e-12);
  EXPECT_EQ(r.non_depositing.wipes, 1u);
  EXPECT_EQ(r.non_depositing.retracts, 1u);
  EXPECT_EQ(r.non_depositing.primes, 1u);
  EXPECT_EQ(r.non_depositing.blobs, 1u);
  // Centroid: 1 at (5, 0, 0), 0.25 at (15, 0, 1), 1 at (17.5, 0, 1).
  expect_vec(r.model_total.volume.centroid(), Vec3((5 + 0.25 * 15 + 17.5) / 2.25, 0, 1.25 / 2.25),
             1e-12);
}

TEST(GcodeConventions, AMoveAfterARetractionRefillsBeforeItDeposits) {
  // No unretraction: the first 1 mm of the move's E refills the nozzle.
  const ExtrusionReport r = measured(";TYPE:Perimeter\nG1 X10 E1\nG1 E0\nG1 X20 E1.5\n");
  EXPECT_NEAR(r.model_total.volume.zeroth, 1.5, 1e-12);
  EXPECT_NEAR(r.non_depositing.primed_mm, 1.0, 1e-12);
}

TEST(GcodeConventions, LinearEIsFilamentLengthTimesCrossSection) {
  ReadOptions o;
  o.filament_diameter_mm = 1.75;
  const FeatureTotals t = model_of("G1 X10 E2\n", o);
  EXPECT_NEAR(t.volume.zeroth, 2.0 * kPi * 1.75 * 1.75 / 4.0, 1e-12);
  EXPECT_NEAR(t.filament_mm, 2.0, 1e-12);
}

TEST(GcodeConventions, FilamentDiameterComesFromTheTrailingConfig) {
  const std::string text =
      ";TYPE:Perimeter\nG1 X10 E2\n; prusaslicer_config = begin\n; filament_diameter = 2.85,1.75\n";
  auto r = measure_gcode_text(text);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  EXPECT_NEAR(r->model_total.volume.zeroth, 2.0 * kPi * 2.85 * 2.85 / 4.0, 1e-12);
  EXPECT_EQ(r->filament_diameter_source, "file");
  // The caller's diameter wins over the file's.
  ReadOptions o;
  o.filament_diameter_mm = 1.75;
  r = measure_gcode_text(text, o);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->model_total.volume.zeroth, 2.0 * kPi * 1.75 * 1.75 / 4.0, 1e-12);
  EXPECT_EQ(r->filament_diameter_source, "caller");
}

TEST(GcodeConventions, NoDiameterAnywhereIsAnErrorThatSaysWhatToDo) {
  auto r = measure_gcode_text(";FLAVOR:Marlin\n;TYPE:WALL-OUTER\nG1 X10 E2\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("--filament-diameter"), std::string::npos);
}

TEST(GcodeConventions, VolumetricEIsVolume) {
  ReadOptions o;
  o.filament_diameter_mm = 1.75;
  const double area = kPi * 1.75 * 1.75 / 4.0;
  // PrusaSlicer: the flag is in the trailing config, after every move.
  ExtrusionReport r = measured(";TYPE:Perimeter\nG1 X10 E2\n; use_volumetric_e = 1\n", o);
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.0, 1e-12);
  EXPECT_NEAR(r.model_total.filament_mm, 2.0 / area, 1e-12);
  EXPECT_TRUE(r.volumetric);
  // Marlin's M200 D switches it on and D0 off again.
  r = measured(";TYPE:Perimeter\nM200 D1.75\nM83\nG1 X10 E2\nM200 D0\nG1 X20 E2\n", o);
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.0 + 2.0 * area, 1e-12);
  // Cura's volumetric flavours, with no diameter needed.
  auto v = measure_gcode_text(";FLAVOR:UltiGCode\n;TYPE:WALL-OUTER\nG1 X10 E3\n");
  ASSERT_TRUE(v.ok()) << v.error().describe();
  EXPECT_NEAR(v->model_total.volume.zeroth, 3.0, 1e-12);
  v = measure_gcode_text(";FLAVOR:Marlin(Volumetric)\n;TYPE:FILL\nG1 X10 E4\n");
  ASSERT_TRUE(v.ok());
  EXPECT_NEAR(v->model_total.volume.zeroth, 4.0, 1e-12);
}

TEST(GcodeConventions, G20MeansInches) {
  const ExtrusionReport r = measured(";TYPE:Perimeter\nG20\nG1 X1 E0.1\nG21\nG1 X30 E2.64\n");
  // 0.1 in of filament = 2.54 mm, then 0.1 mm more in millimetres.
  EXPECT_NEAR(r.model_total.volume.zeroth, 2.64, 1e-12);
  EXPECT_NEAR(r.model_max.x(), 30.0, 1e-12);
  EXPECT_NEAR(r.by_object_and_feature.at("").at("Perimeter").path_mm, 30.0, 1e-12);
}

TEST(GcodeConventions, ArcWithCentreFollowsTheCircle) {
  // A counter-clockwise half circle of radius 10 about the origin, through (0, 10).
  const FeatureTotals ccw = model_of("G1 X10 Y0\nG3 X-10 Y0 I-10 J0 E3\n");
  EXPECT_NEAR(ccw.volume.zeroth, 3.0, 1e-12);
  EXPECT_NEAR(ccw.path_mm / (10 * kPi), 1.0, 1e-4);
  // Centroid of a half-circle arc: 2r/π from the centre.
  expect_vec(ccw.volume.centroid(), Vec3(0, 20 / kPi, 0), 1e-3);
  // Chords within 1e-6 mm of the arc: length and centroid to 1e-7.
  ReadOptions fine;
  fine.arc_tolerance_mm = 1e-6;
  const FeatureTotals exact = model_of("G1 X10 Y0\nG3 X-10 Y0 I-10 J0 E3\n", fine);
  EXPECT_NEAR(exact.path_mm / (10 * kPi), 1.0, 1e-7);
  expect_vec(exact.volume.centroid(), Vec3(0, 20 / kPi, 0), 1e-6);
  // Clockwise: through (0, -10).
  const FeatureTotals cw = model_of("G1 X10 Y0\nG2 X-10 Y0 I-10 J0 E3\n");
  expect_vec(cw.volume.centroid(), Vec3(0, -20 / kPi, 0), 1e-3);
  // A full circle when the end is the start.
  const FeatureTotals full = model_of("G1 X10 Y0\nG2 X10 Y0 I-10 J0 E1\n");
  EXPECT_NEAR(full.path_mm / (20 * kPi), 1.0, 1e-4);
  expect_vec(full.volume.centroid(), Vec3(0, 0, 0), 1e-9);
  // Relative I/J with relative XY (G91) and a helix: length √((rθ)² + h²).
  const FeatureTotals helix = model_of("G1 X10 Y0\nG91\nG3 X0 Y0 Z2 I-10 J0 E1\n");
  EXPECT_NEAR(helix.path_mm / std::hypot(20 * kPi, 2.0), 1.0, 1e-4);
}

TEST(GcodeConventions, ArcWithRadiusTakesTheShortOrTheLongWay) {
  // Clockwise from (10,0) to (0,10), R>0: the quarter circle about (10,10).
  const FeatureTotals quarter = model_of("G1 X10 Y0\nG2 X0 Y10 R10 E1\n");
  EXPECT_NEAR(quarter.path_mm / (5 * kPi), 1.0, 1e-4);
  // Centroid of a quarter arc: r·sin(π/4)/(π/4) from the centre, along the bisector.
  const double d = 10 * std::sin(kPi / 4) / (kPi / 4);
  expect_vec(quarter.volume.centroid(), Vec3(10 - d / std::sqrt(2.0), 10 - d / std::sqrt(2.0), 0),
             1e-3);
  // R<0: the three-quarter circle.
  const FeatureTotals long_way = model_of("G1 X10 Y0\nG2 X0 Y10 R-10 E1\n");
  EXPECT_NEAR(long_way.path_mm / (15 * kPi), 1.0, 1e-4);
  // Counter-clockwise short way goes about the origin.
  const FeatureTotals ccw = model_of("G1 X10 Y0\nG3 X0 Y10 R10 E1\n");
  EXPECT_NEAR(ccw.path_mm / (5 * kPi), 1.0, 1e-4);
  expect_vec(ccw.volume.centroid(), Vec3(d / std::sqrt(2.0), d / std::sqrt(2.0), 0), 1e-3);
}

TEST(GcodeConventions, ArcWithoutCentreIsAnErrorWithItsLine) {
  const Error e = failure(";TYPE:Perimeter\nG1 X10\nG2 X0 Y10 E1\n");
  EXPECT_EQ(e.code, ErrorCode::kParse);
  EXPECT_EQ(e.where, "bad.gcode:3");
}

TEST(GcodeConventions, ALineDepositsAUniformRod) {
  // 1 mm³ along x from 0 to 12: inertia about its centre L²/12 across, 0 along.
  const FeatureTotals t = model_of("G1 X0 Y0 Z0\nG1 X12 E1\n");
  const Mat3 inertia = t.volume.inertia_about_centroid();
  EXPECT_NEAR(inertia(0, 0), 0.0, 1e-9);
  EXPECT_NEAR(inertia(1, 1), 12.0, 1e-9);
  EXPECT_NEAR(inertia(2, 2), 12.0, 1e-9);
}

TEST(GcodeConventions, BeadsCanBeCentredHalfALayerBelowTheNozzle) {
  const std::string layers =
      "G1 Z0.3\nG1 X10 E1\nG1 Z0.5\nG1 X0 E2\nG1 Z0.7\nG1 X10 E3\nG1 Z0.9 E2.5\nG1 E3\n";
  EXPECT_NEAR(model_of(layers).volume.centroid().z(), 0.5, 1e-12);
  ReadOptions o;
  o.bead_below_nozzle = true;
  // Layers 0–0.3, 0.3–0.5, 0.5–0.7: bead centres 0.15, 0.4, 0.6.
  EXPECT_NEAR(model_of(layers, o).volume.centroid().z(), (0.15 + 0.4 + 0.6) / 3, 1e-12);
}

TEST(GcodeConventions, FeatureLabelsSortModelFromExcluded) {
  const ExtrusionReport r = measured(
      "G1 X1 E1\n"  // before any label: start code
      ";TYPE:Skirt/Brim\nG1 X2 E2\n"
      ";TYPE:External perimeter\nG1 X3 E3\n"
      ";TYPE:Internal infill\nG1 X4 E4\n"
      ";TYPE:Top solid infill\nG1 X5 E5\n"
      ";TYPE:Support material\nG1 X6 E6\n"
      ";TYPE:Wipe tower\nG1 X7 E7\n"
      "; FEATURE: Sparse infill\nG1 X8 E8\n"
      ";TYPE:SKIN\nG1 X9 E9\n"
      ";TYPE:Mystery\nG1 X10 E10\n");
  auto vol = [&](FeatureClass c) { return r.by_class[static_cast<std::size_t>(c)].volume.zeroth; };
  EXPECT_NEAR(vol(FeatureClass::kUnlabelled), 1, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kSkirtBrim), 1, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kWall), 1, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kSparseInfill), 2, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kSolidInfill), 2, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kSupport), 1, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kWipeTower), 1, 1e-12);
  EXPECT_NEAR(vol(FeatureClass::kOtherModel), 1, 1e-12);
  EXPECT_NEAR(r.model_total.volume.zeroth, 6, 1e-12);
  EXPECT_NEAR(r.excluded_total.volume.zeroth, 4, 1e-12);
  EXPECT_EQ(r.warnings.size(), 2u);  // the unknown label and the unlabelled start
}

TEST(GcodeConventions, ObjectLabelsOfEachSlicer) {
  const ExtrusionReport r = measured(
      ";TYPE:Skirt/Brim\nG1 X1 E1\n"
      "; printing object cube.stl id:0 copy 0\n;TYPE:Perimeter\nG1 X2 E2\n"
      "; stop printing object cube.stl id:0 copy 0\n"
      ";MESH:ball.stl\n;TYPE:WALL-OUTER\nG1 X3 E3\n"
      ";MESH:NONMESH\n;TYPE:SUPPORT\nG1 X4 E4\n"
      "EXCLUDE_OBJECT_START NAME=cone\n;TYPE:Perimeter\nG1 X5 E5\nEXCLUDE_OBJECT_END NAME=cone\n"
      "M486 S3\nG1 X6 E6\nM486 S-1\n"
      "; start printing object, unique label id: 15\nG1 X7 E7\n"
      "; stop printing object, unique label id: 15\n");
  const auto& o = r.by_object_and_feature;
  EXPECT_NEAR(o.at("").at("Skirt/Brim").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("cube.stl id:0 copy 0").at("Perimeter").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("ball.stl").at("WALL-OUTER").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("").at("SUPPORT").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("cone").at("Perimeter").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("M486 id 3").at("Perimeter").volume.zeroth, 1, 1e-12);
  EXPECT_NEAR(o.at("label id 15").at("Perimeter").volume.zeroth, 1, 1e-12);
}

TEST(GcodeConventions, ReadsLayersTimesFootersAndTheSlicer) {
  ExtrusionReport r = measured(
      "; generated by PrusaSlicer 2.5.0 on 2026-12-12 at 17:14:47 UTC\n"
      ";LAYER_CHANGE\n;Z:0.2\n;TYPE:Perimeter\nG1 X1 E1\n;LAYER_CHANGE\n;Z:0.4\nG1 X2 E2\n"
      "; filament used [mm] = 2.00, 0.5\n; filament used [cm3] = 0.01\n"
      "; estimated printing time (normal mode) = 1d 1h 2m 3s\n"
      "; estimated printing time (silent mode) = 9h\n");
  EXPECT_EQ(r.slicer, "PrusaSlicer 2.5.0");
  EXPECT_EQ(r.layers, 2u);
  ASSERT_TRUE(r.estimated_time_s);
  EXPECT_DOUBLE_EQ(*r.estimated_time_s, 86400 + 3600 + 120 + 3);
  ASSERT_TRUE(r.footer_filament_mm);
  EXPECT_DOUBLE_EQ(*r.footer_filament_mm, 2.5);
  EXPECT_DOUBLE_EQ(*r.footer_filament_cm3, 0.01);

  r = measured(
      ";FLAVOR:Marlin\n;TIME:6666\n;Filament used: 0m\n;Generated with Cura_SteamEngine 4.13.0\n"
      ";LAYER_COUNT:2\n;LAYER:0\n;TYPE:FILL\nG1 X1 E1\n;TIME_ELAPSED:10.5\n;LAYER:1\nG1 X2 E2\n"
      ";TIME_ELAPSED:20.25\n");
  EXPECT_EQ(r.slicer, "Cura_SteamEngine 4.13.0");
  EXPECT_EQ(r.flavor, "Marlin");
  EXPECT_EQ(r.layers, 2u);
  EXPECT_DOUBLE_EQ(*r.estimated_time_s, 20.25);  // the placeholder ;TIME:6666 is not it
  EXPECT_FALSE(r.footer_filament_mm);            // nor is "0m"
  r = measured(";TIME:3600\n;Filament used: 1.5m, 0.25m\n;TYPE:FILL\nG1 X1 E1\n");
  EXPECT_DOUBLE_EQ(*r.estimated_time_s, 3600);
  EXPECT_DOUBLE_EQ(*r.footer_filament_mm, 1750);
}

TEST(GcodeConventions, RegionClassifierSplitsLongMoves) {
  ReadOptions o;
  o.region_of =
      box_classifier({{Vec3(-1, -1, -1), Vec3(5, 1, 1), 0}, {Vec3(5, -1, -1), Vec3(10, 1, 1), 1}});
  o.region_step_mm = 0.5;
  const ExtrusionReport r = measured(";TYPE:Internal infill\nG1 X10 E10\nG1 X12 E12\n", o);
  ASSERT_EQ(r.by_region.size(), 2u);
  const auto infill = static_cast<std::size_t>(FeatureClass::kSparseInfill);
  EXPECT_NEAR(r.by_region[0][infill].volume.zeroth, 5, 1e-9);
  EXPECT_NEAR(r.by_region[1][infill].volume.zeroth, 5, 1e-9);
  EXPECT_NEAR(r.outside_regions[infill].volume.zeroth, 2, 1e-9);
  expect_vec(r.by_region[1][infill].volume.centroid(), Vec3(7.5, 0, 0), 1e-9);
  EXPECT_NEAR(model_sum(r.by_region[0]).volume.zeroth, 5, 1e-9);
}

TEST(GcodeReader, GarbageIsAParseErrorAtItsLine) {
  Error e = failure("solid cube\n  facet normal 0 0 1\n");
  EXPECT_EQ(e.code, ErrorCode::kParse);
  EXPECT_EQ(e.where, "bad.gcode:1");
  e = failure("G1 X0\nG1 X1 E1\nG1 X1.2.3 E2\n");
  EXPECT_EQ(e.where, "bad.gcode:3");
  EXPECT_NE(e.message.find("column 5"), std::string::npos) << e.message;
  e = failure(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  EXPECT_EQ(e.code, ErrorCode::kParse);
  e = failure("");
  EXPECT_EQ(e.code, ErrorCode::kParse);  // no moves
  e = failure("; just comments\n");
  EXPECT_EQ(e.code, ErrorCode::kParse);
  e = failure("G1 X1e400\nG1 X2000000 E1\n");
  EXPECT_EQ(e.where, "bad.gcode:2");  // out of range
}

TEST(GcodeReader, LongLinesAreLimited) {
  ReadOptions o;
  o.max_line_bytes = 1000;
  Error e = failure("G1 X1 E1\nG1" + std::string(5000, ' ') + "X2\n", o);
  EXPECT_EQ(e.code, ErrorCode::kLimit);
  EXPECT_EQ(e.where, "bad.gcode:2");
  // An over-long comment (PrusaSlicer's config can be long) is cut, not refused.
  o.filament_diameter_mm = kUnitAreaDiameter;
  auto r = measure_gcode_text(
      ";TYPE:Perimeter\n; " + std::string(5000, 'x') + "\nG1 X1 E1\n; " + std::string(3000, 'y'),
      o);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  EXPECT_EQ(r->truncated_comment_lines, 2u);
  EXPECT_NEAR(r->model_total.volume.zeroth, 1, 1e-12);
  EXPECT_EQ(r->lines, 4u);
}

TEST(GcodeReader, SplitsLinesAcrossChunksInBoundedMemory) {
  const std::string text = "a\r\nbb\n\nccc\nlast";
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 64u}) {
    LineLimits limits;
    limits.chunk_bytes = chunk;
    limits.max_line_bytes = 16;
    std::string joined;
    std::size_t count = 0;
    Status s = split_lines(text, limits, [&](std::string_view line, std::size_t n) {
      joined += std::string(line) + "|";
      count = n;
      return ok_status();
    });
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(joined, "a|bb||ccc|last|") << chunk;
    EXPECT_EQ(count, 5u);
  }
}

TEST(GcodeReader, SurvivesMutatedFiles) {
  // Byte flips, insertions and cuts of a real-looking file: an error or a finite report,
  // never a crash (run under ASan/UBSan in the sanitizer build).
  const std::string base =
      "; generated by PrusaSlicer 2.5.0 on x\nG21\nG90\nM83\n;TYPE:Perimeter\n"
      "; printing object a id:0 copy 0\nG1 X10 Y0 E1\nG2 X0 Y10 R10 E2\nG3 X10 Y0 I5 J-5 E1\n"
      "G91\nG1 X1 E.5\nG90\nG92 E0\nG10\nG11\nM200 D1.75\nG1 X20 E1\n;TYPE:FILL\n"
      ";MESH:b\nG20\nG1 X1 E0.01\nG21\nN5 G1 X3*12\nM117 hi\n; filament_diameter = 1.75\n";
  std::mt19937 rng(11);
  const std::string alphabet = "GXYZEIJR0123456789.-; \n*\"M";
  for (int round = 0; round < 3000; ++round) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.insert(at, 1, static_cast<char>(rng() % 256));
          break;
        default:
          text.erase(at, 1 + rng() % 8);
          break;
      }
    }
    auto r = measure_gcode_text(text);
    if (!r.ok()) {
      EXPECT_FALSE(r.error().message.empty());
      continue;
    }
    const auto& m = r->model_total.volume;
    EXPECT_TRUE(std::isfinite(m.zeroth) && m.first.allFinite() && m.second.allFinite()) << text;
    EXPECT_TRUE(std::isfinite(r->excluded_total.volume.zeroth));
  }
}

TEST(GcodeReader, MissingFileIsAnIoError) {
  auto r = measure_gcode("/nonexistent/file.gcode");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_EQ(r.error().where, "/nonexistent/file.gcode");
}

}  // namespace
}  // namespace rolypoly::gcode
