#pragma once
// Text for an XML attribute value or element: markup escaped, the characters XML 1.0
// forbids dropped. Shared by every 3MF writer (core, PrusaSlicer and Cura flavours).

#include <string>
#include <string_view>

namespace rolypoly::threemf {

std::string xml_escaped(std::string_view text);

}  // namespace rolypoly::threemf
