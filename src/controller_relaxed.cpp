#include <string>

#include "controller_workspace.hpp"

namespace wbid {

using namespace detail;

Solution& Controller::solve_relaxed(unsigned mask, const std::string& why) {
  const auto t0 = Clock::now();
  Workspace& ws = workspace(mask, true);
  current_ = &ws;
  solution_ = &ws.solution;
  Solution& sol = ws.solution;
  ws.formulation.build(state_, contacts_, tasks_, constraints_, ws.qp);
  const int hard_eq = ws.qp.n_eq() - contacts_.motion_rows();
  ws.relaxation.relax(ws.qp, hard_eq, ws.formulation.inequality_blocks(), torque_limits_.get(),
                      settings_.relaxation);
  const auto t1 = Clock::now();
  ws.solver->solve(ws.relaxation.problem(), ws.result);
  if (ws.result.status != QpStatus::Solved && std::string(ws.solver->name()) != "eiquadprog") {
    // The relaxed QP is badly conditioned (large slack weights, lightly regularised forces):
    // DAQP may stop at its iteration limit where the primal-dual eiquadprog converges.
    if (!ws.fallback) ws.fallback = make_solver("eiquadprog");
    ws.fallback->solve(ws.relaxation.problem(), ws.result);
  }
  sol.timings = {};
  sol.timings.build = micros(t0, t1);
  sol.timings.solve = micros(t1, Clock::now());
  sol.iterations = ws.result.iterations;
  sol.objective = ws.result.objective;
  const QpProblem& relaxed = ws.relaxation.problem();
  if (ws.result.status != QpStatus::Solved || !ws.result.y.allFinite())
    return damp(ws, why + "; relaxed QP " + to_string(ws.result.status));
  const std::string violation = check_solution(relaxed.A, relaxed.b, ws.result.y, relaxed, ws.result.y,
                                               ws.eq_residual, ws.in_values);
  if (!violation.empty()) return damp(ws, why + "; relaxed " + violation);
  ws.formulation.recover(ws.result.y.head(ws.relaxation.num_variables()), state_, contacts_, sol.qdd,
                         sol.tau, sol.f);
  if (!sol.tau.allFinite()) return damp(ws, why + "; relaxed QP: non-finite torques");
  sol.status = SolveStatus::Relaxed;
  sol.message = "relaxed (" + why + "): contact accelerations off by up to " +
                std::to_string(ws.relaxation.contact_residual(ws.result.y)) +
                ", joint-limit and constraint rows by up to " + std::to_string(ws.relaxation.max_slack(ws.result.y));
  return sol;
}

Solution& Controller::damp(Workspace& ws, const std::string& why) {
  Solution& sol = fail(ws, SolveStatus::Damping, "damping mode (" + why + ")");
  const auto qd = state_.v().tail(robot_.na());
  sol.tau = (-settings_.relaxation.damping * qd).cwiseMax(torque_limits_->tau_min()).cwiseMin(torque_limits_->tau_max());
  if (!sol.tau.allFinite()) sol.tau.setZero();
  return sol;
}

}  // namespace wbid
