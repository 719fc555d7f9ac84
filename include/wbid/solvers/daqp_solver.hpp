#pragma once
#include <memory>

#include "wbid/solvers/qp_solver.hpp"

namespace wbid {

/// DAQP (Arnström, Bemporad, Axehill): a dual active-set solver that keeps its working set from
/// one solve to the next (warm start). Needs H positive definite. Equalities are immutable
/// active rows.
class DaqpSolver : public QpSolver {
 public:
  DaqpSolver();
  ~DaqpSolver() override;
  const char* name() const override { return "daqp"; }
  void solve(const QpProblem& qp, QpResult& result) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbid
