// The slicers' layer markers (gcode/layer_marker.h), as each writes them, and their use by
// the interpreter (layer counts) and the pause insertion (the layer's height).

#include "gcode/layer_marker.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "gcode/measure.h"
#include "gcode/pause_insert.h"

namespace rolypoly::gcode {
namespace {

TEST(LayerMarker, EachSlicersMarkerIsKnown) {
  EXPECT_EQ(layer_marker("LAYER_CHANGE"), LayerMarker::kLayerChange);  // PrusaSlicer, OrcaSlicer
  EXPECT_EQ(layer_marker("LAYER:12"), LayerMarker::kCuraLayer);        // Cura
  EXPECT_EQ(layer_marker("LAYER:-3"), LayerMarker::kCuraLayer);        // Cura's raft layers
  EXPECT_EQ(layer_marker("CHANGE_LAYER"), LayerMarker::kChangeLayer);  // BambuStudio
}

TEST(LayerMarker, OtherCommentsAreNoMarker) {
  for (const char* c : {"LAYER_COUNT:20", "layer_height = 0.2", "Layer height: 0.2",
                        "LAYER_CHANGED", "AFTER_LAYER_CHANGE", "Z:0.2", "Z_HEIGHT: 0.2", ""})
    EXPECT_EQ(layer_marker(c), LayerMarker::kNone) << c;
}

TEST(LayerMarker, TheHeightFollowsInTheSlicersOwnComment) {
  EXPECT_EQ(layer_z_of(LayerMarker::kLayerChange, "Z:0.4"), 0.4);
  EXPECT_EQ(layer_z_of(LayerMarker::kChangeLayer, "Z_HEIGHT: 0.4"), 0.4);
  // Each slicer's own key only, a whole number only; Cura writes none.
  EXPECT_FALSE(layer_z_of(LayerMarker::kLayerChange, "Z_HEIGHT: 0.4"));
  EXPECT_FALSE(layer_z_of(LayerMarker::kChangeLayer, "Z:0.4"));
  EXPECT_FALSE(layer_z_of(LayerMarker::kLayerChange, "Z:0.4mm"));
  EXPECT_FALSE(layer_z_of(LayerMarker::kLayerChange, "Z:"));
  EXPECT_FALSE(layer_z_of(LayerMarker::kCuraLayer, "Z:0.4"));
}

// Three layers of each slicer's G-code.
const char* kPrusa =
    "M83\n;LAYER_CHANGE\n;Z:0.2\nG1 Z0.2\nG1 X10 Y0 E1\n;LAYER_CHANGE\n;Z:0.4\nG1 Z0.4\n"
    "G1 X0 Y0 E1\n;LAYER_CHANGE\n;Z:0.6\nG1 Z0.6\nG1 X10 Y0 E1\n";
const char* kBambu =
    "M83\n; CHANGE_LAYER\n; Z_HEIGHT: 0.2\n; LAYER_HEIGHT: 0.2\nG1 Z.2\nG1 X10 Y0 E1\n"
    "; CHANGE_LAYER\n; Z_HEIGHT: 0.4\n; LAYER_HEIGHT: 0.2\nG1 Z.6\nG1 Z.4\nG1 X0 Y0 E1\n"
    "; CHANGE_LAYER\n; Z_HEIGHT: 0.6\n; LAYER_HEIGHT: 0.2\nG1 Z.6\nG1 X10 Y0 E1\n";
const char* kCura =
    ";FLAVOR:Marlin\nM83\n;LAYER:0\nG0 X0 Y0 Z0.2\nG1 X10 Y0 E1\n;LAYER:1\nG0 X10 Y0 Z0.4\n"
    "G1 X0 Y0 E1\n;LAYER:2\nG0 X0 Y0 Z0.6\nG1 X10 Y0 E1\n";

TEST(LayerMarker, TheInterpreterCountsEachSlicersLayers) {
  for (const char* g : {kPrusa, kBambu, kCura}) {
    ReadOptions o;
    o.filament_diameter_mm = 1.75;
    auto r = measure_gcode_text(g, o);
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_EQ(r->layers, 3u) << g;
  }
}

TEST(LayerMarker, ThePauseGoesBeforeTheFirstLayerAboveTheRoofForEachSlicer) {
  PauseSpec spec;
  spec.closing_z_mm = 0.3;
  spec.command = "M601";
  // The line of each file's second layer marker.
  for (const auto& [g, second_marker] :
       {std::pair{kPrusa, 6u}, std::pair{kBambu, 7u}, std::pair{kCura, 6u}}) {
    PauseResult r;
    auto out = insert_pause(g, spec, &r);
    ASSERT_TRUE(out) << out.error().describe();
    EXPECT_TRUE(r.inserted) << g;
    EXPECT_DOUBLE_EQ(r.layer_z_mm, 0.4) << g;
    EXPECT_EQ(r.before_line, second_marker) << g;
    const std::size_t pause = out->find("M601");
    ASSERT_NE(pause, std::string::npos);
    // After the first layer's deposit, before the second layer's.
    EXPECT_LT(out->find("X10 Y0 E1"), pause) << *out;
    EXPECT_GT(out->find("X0 Y0 E1"), pause) << *out;
  }
}

}  // namespace
}  // namespace rolypoly::gcode
