#pragma once
#include <memory>

#include "wbid/solvers/qp_solver.hpp"

namespace wbid {

/// ProxSuite's dense ProxQP with tight tolerances (1e-9; the QPs here are ill-conditioned and
/// looser settings give wrong forces or false infeasibility), warm-started when the sizes repeat.
class ProxQpSolver : public QpSolver {
 public:
  ProxQpSolver();
  ~ProxQpSolver() override;
  const char* name() const override { return "proxqp"; }
  void solve(const QpProblem& qp, QpResult& result) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbid
