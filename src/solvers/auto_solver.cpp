#include "wbid/solvers/auto_solver.hpp"

namespace wbid {

void AutoSolver::solve(const QpProblem& qp, QpResult& result) {
  const bool new_shape = qp.n() != n_ || qp.n_eq() != n_eq_ || qp.n_in() != n_in_;
  if (new_shape) {  // size both backends now
    eiquadprog_.solve(qp, spare_);
    n_ = qp.n(), n_eq_ = qp.n_eq(), n_in_ = qp.n_in();
  }
  if (new_shape || last_active_ || qp.n_eq() > 0) {
    daqp_.solve(qp, result);
  } else {
    eiquadprog_.solve(qp, result);
    if (result.status != QpStatus::Solved) daqp_.solve(qp, result);  // a second opinion
  }
  last_active_ = result.status != QpStatus::Solved || result.active.any();
}

}  // namespace wbid
