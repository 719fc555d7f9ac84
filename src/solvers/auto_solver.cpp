#include "wbid/solvers/auto_solver.hpp"

namespace wbid {

void AutoSolver::solve(const QpProblem& qp, QpResult& result) {
  if (qp.n() != n_ || qp.n_eq() != n_eq_ || qp.n_in() != n_in_) {  // size the fallback now
    eiquadprog_.solve(qp, spare_);
    n_ = qp.n(), n_eq_ = qp.n_eq(), n_in_ = qp.n_in();
  }
  daqp_.solve(qp, result);
  if (result.status != QpStatus::Solved) eiquadprog_.solve(qp, result);  // a second opinion
}

}  // namespace wbid
