#pragma once
// The library prints nothing: long steps report progress through this callback, and the
// CLI decides whether to draw a bar on stderr.

#include <functional>
#include <string_view>

namespace rolypoly {

// stage: short name ("validating", "region moments"); fraction in [0, 1].
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

inline void report_progress(const ProgressFn& fn, std::string_view stage, double fraction) {
  if (fn) fn(stage, fraction);
}

}  // namespace rolypoly
