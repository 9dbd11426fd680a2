#pragma once
// A copy of a design folder whose U is moved aside on its base, as a toy glued off its jig's
// cut-out: the prints of the design then sit off this copy's axis. The tests of verify and
// postprocess make leaning toys this way, independent of how well the design fits its slicer.
#include <string>

namespace rolypoly::test {

// Copies design.json and base.stl of `folder` into `into` (made if missing) with upper.stl
// moved by dx_mm along x; returns the copy's design.json. Reuses `into` when it exists.
std::string design_with_upper_moved(const std::string& folder, const std::string& into,
                                    double dx_mm);

}  // namespace rolypoly::test
