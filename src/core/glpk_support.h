#pragma once
// What every GLPK user here needs: the problem freed on every path, the library's terminal
// output silenced while we use it, and one simplex call that reports a usable status.

#include <glpk.h>

#include <cstddef>
#include <memory>

namespace rolypoly {

struct LpDeleter {
  void operator()(glp_prob* lp) const { glp_delete_prob(lp); }
};
using Lp = std::unique_ptr<glp_prob, LpDeleter>;

// GLPK's terminal output off while we use it (the library never prints).
class QuietGlpk {
 public:
  QuietGlpk() : previous_(glp_term_out(GLP_OFF)) {}
  ~QuietGlpk() { glp_term_out(previous_); }
  QuietGlpk(const QuietGlpk&) = delete;
  QuietGlpk& operator=(const QuietGlpk&) = delete;

 private:
  int previous_;
};

enum class LpStatus { kOptimal, kInfeasible, kFailed };

// meth: GLP_DUALP for boxed LPs (bound flips are cheap there), GLP_PRIMAL for degenerate
// ones that stall the dual simplex. Presolve is off, so a basis carries over between calls.
LpStatus run_simplex(glp_prob* lp, std::size_t columns, int meth);

}  // namespace rolypoly
