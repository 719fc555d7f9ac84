#pragma once

#include "wbid/solvers/daqp_solver.hpp"
#include "wbid/solvers/eiquadprog_solver.hpp"

namespace wbid {

/// "auto": DAQP warm-started from its last working set — when that set is empty DAQP checks the
/// unconstrained optimum first, one Cholesky factorisation for a robot whose limits and cones are
/// all slack — and Goldfarb–Idnani (eiquadprog) as a second opinion when DAQP fails.
/// Measured (callgrind, per step): cheaper than choosing eiquadprog for the QPs whose last
/// solution had no active inequality, by 8k instructions on HyQ standing (130k → 122k) and 21k
/// on Talos (519k → 498k).
/// Both backends are set up on the first solve of a shape, so a later fallback allocates nothing.
class AutoSolver : public QpSolver {
 public:
  const char* name() const override { return "auto"; }
  void solve(const QpProblem& qp, QpResult& result) override;

 private:
  DaqpSolver daqp_;
  EiquadprogSolver eiquadprog_;
  QpResult spare_;
  int n_ = -1, n_eq_ = -1, n_in_ = -1;
};

}  // namespace wbid
