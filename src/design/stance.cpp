#include "design/stance.h"

#include <cassert>

namespace rolypoly::design {

std::string_view to_string(Stance stance) {
  switch (stance) {
    case Stance::kRightsItself:
      return "rights itself";
    case Stance::kLeans:
      return "rights itself but leans";
    case Stance::kFalls:
      return "does not right itself";
  }
  return "does not right itself";
}

Stance stance_of(const ToyCheck& check, double max_lean_deg) {
  assert(max_lean_deg > 0 && "stance_of needs a positive allowed lean");
  if (!check.rights_itself()) return Stance::kFalls;
  if (check.lean_deg > max_lean_deg) return Stance::kLeans;
  return Stance::kRightsItself;
}

}  // namespace rolypoly::design
