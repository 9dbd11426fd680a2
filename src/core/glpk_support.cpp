#include "core/glpk_support.h"

#include <algorithm>

namespace rolypoly {

LpStatus run_simplex(glp_prob* lp, std::size_t columns, int meth) {
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.meth = meth;
  parm.r_test = GLP_RT_FLIP;
  parm.presolve = GLP_OFF;  // keep the basis between LPs, and report infeasibility as a status
  parm.it_lim = static_cast<int>(std::min<std::size_t>(100000 + 50 * columns, 50'000'000));
  int ret = glp_simplex(lp, &parm);
  if (ret == GLP_EBADB || ret == GLP_ESING || ret == GLP_ECOND) {
    glp_adv_basis(lp, 0);
    ret = glp_simplex(lp, &parm);
  }
  if (ret != 0) return LpStatus::kFailed;
  switch (glp_get_status(lp)) {
    case GLP_OPT:
      return LpStatus::kOptimal;
    case GLP_NOFEAS:
      return LpStatus::kInfeasible;
    default:
      break;
  }
  // The dual simplex reports primal infeasibility as dual unboundedness.
  if (glp_get_dual_stat(lp) == GLP_NOFEAS || glp_get_prim_stat(lp) == GLP_NOFEAS) {
    return LpStatus::kInfeasible;
  }
  return LpStatus::kFailed;
}

}  // namespace rolypoly
