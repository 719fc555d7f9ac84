#pragma once
#include <memory>

#include "wbid/solvers/qp_solver.hpp"

namespace wbid {

/// eiquadprog's EiquadprogFast. Needs H positive definite (the formulations ensure it). Each
/// two-sided row becomes up to two one-sided rows.
class EiquadprogSolver : public QpSolver {
 public:
  EiquadprogSolver();
  ~EiquadprogSolver() override;
  const char* name() const override { return "eiquadprog"; }
  void solve(const QpProblem& qp, QpResult& result) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbid
