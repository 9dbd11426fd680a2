#pragma once
// The comments slicers write where a layer starts, and the layer's height they write after it
// (docs/slicers.md): PrusaSlicer and OrcaSlicer ";LAYER_CHANGE" then ";Z:0.4", Cura ";LAYER:1"
// (the height only in the next move), BambuStudio "; CHANGE_LAYER" then "; Z_HEIGHT: 0.4".

#include <optional>
#include <string_view>

namespace rolypoly::gcode {

enum class LayerMarker {
  kNone,
  kLayerChange,  // PrusaSlicer, OrcaSlicer: ;LAYER_CHANGE
  kCuraLayer,    // Cura: ;LAYER:n
  kChangeLayer,  // BambuStudio: ; CHANGE_LAYER
};

// The marker a comment is (its text after ';', without surrounding blanks), or kNone.
LayerMarker layer_marker(std::string_view comment);

// The layer's nozzle height in mm stated by a comment after `marker` (PrusaSlicer's "Z:0.4",
// BambuStudio's "Z_HEIGHT: 0.4"), or nullopt (Cura states none).
std::optional<double> layer_z_of(LayerMarker marker, std::string_view comment);

}  // namespace rolypoly::gcode
