#include "gcode/layer_marker.h"

#include <charconv>
#include <cmath>

#include "core/text.h"

namespace rolypoly::gcode {

LayerMarker layer_marker(std::string_view comment) {
  if (comment == "LAYER_CHANGE") return LayerMarker::kLayerChange;
  if (comment.starts_with("LAYER:")) return LayerMarker::kCuraLayer;
  if (comment == "CHANGE_LAYER") return LayerMarker::kChangeLayer;
  return LayerMarker::kNone;
}

std::optional<double> layer_z_of(LayerMarker marker, std::string_view comment) {
  std::string_view key;
  if (marker == LayerMarker::kLayerChange) key = "Z:";
  if (marker == LayerMarker::kChangeLayer) key = "Z_HEIGHT:";
  if (key.empty() || !comment.starts_with(key)) return std::nullopt;
  const std::string_view number = trim(comment.substr(key.size()));
  double z = 0.0;
  const char* end = number.data() + number.size();
  const auto [at, ec] = std::from_chars(number.data(), end, z);
  if (ec != std::errc() || at != end || !std::isfinite(z)) return std::nullopt;
  return z;
}

}  // namespace rolypoly::gcode
