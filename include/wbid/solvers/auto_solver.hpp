#pragma once
#include "wbid/solvers/daqp_solver.hpp"
#include "wbid/solvers/eiquadprog_solver.hpp"

namespace wbid {

/// "auto": per solve, Goldfarb–Idnani (eiquadprog) for a QP without equalities whose last
/// solution had no active inequality — its start, the unconstrained optimum, is then likely
/// feasible and costs one factorisation — else DAQP, warm-started from its last working set
/// (measured: eiquadprog is the cheaper on the screened QPs of a standing robot, DAQP while torque
/// limits bind in a crawl and on the full formulation's QP with its equalities).
/// Both are set up on the first solve of a shape, so a later switch allocates nothing.
class AutoSolver : public QpSolver {
 public:
  const char* name() const override { return "auto"; }
  void solve(const QpProblem& qp, QpResult& result) override;

 private:
  EiquadprogSolver eiquadprog_;
  DaqpSolver daqp_;
  QpResult spare_;
  int n_ = -1, n_eq_ = -1, n_in_ = -1;
  bool last_active_ = false;
};

}  // namespace wbid
