// The hierarchical solve: the tasks' priority levels, one HierarchySolver cascade per tick.
#include <cmath>
#include <string>

#include "controller_workspace.hpp"

namespace wbid {

using namespace detail;

bool Controller::hierarchical() const {
  const int users = static_cast<int>(tasks_.size()) - kRegularizationTasks;
  int first = -1;  // the priority of the first weighted task
  for (int i = 0; i < users; ++i) {
    if (tasks_[i]->weight() == 0.0) continue;
    if (first < 0) first = tasks_[i]->priority();
    if (tasks_[i]->is_inequality() || tasks_[i]->priority() != first) return true;
  }
  return false;
}

bool Controller::assign_levels() {
  num_levels_ = 0;
  if (!hierarchical()) return false;
  // The distinct priorities of the weighted user tasks, ascending (a handful: insertion).
  const int users = static_cast<int>(tasks_.size()) - kRegularizationTasks;
  level_priority_.clear();  // (keeps its capacity: no allocation once grown)
  for (int i = 0; i < users; ++i) {
    if (tasks_[i]->weight() == 0.0) continue;
    const int p = tasks_[i]->priority();
    auto it = level_priority_.begin();
    while (it != level_priority_.end() && *it < p) ++it;
    if (it == level_priority_.end() || *it != p) level_priority_.insert(it, p);
  }
  num_levels_ = static_cast<int>(level_priority_.size());
  task_level_.resize(tasks_.size());
  for (int i = 0; i < users; ++i) {
    task_level_[i] = -1;
    for (int k = 0; k < num_levels_; ++k)
      if (level_priority_[k] == tasks_[i]->priority()) task_level_[i] = k;
  }
  // The regularisation makes the lowest level's problem definite.
  for (size_t i = users; i < tasks_.size(); ++i) task_level_[i] = num_levels_ - 1;
  return true;
}

std::vector<HierarchyLevel> Controller::hierarchy_levels() const {
  if (!current_ || !current_->hierarchy) return {};
  return {current_->levels.begin(), current_->levels.begin() + num_levels_};
}

Solution& Controller::solve_hierarchy(unsigned mask) {
  const auto t0 = Clock::now();
  Workspace& ws = workspace(mask, false, true);
  current_ = &ws;
  solution_ = &ws.solution;
  Solution& sol = ws.solution;
  if (static_cast<int>(ws.levels.size()) < num_levels_) ws.levels.resize(num_levels_);
  const TaskLevels levels{&task_level_, &ws.levels, num_levels_};
  const bool in_z = ws.formulation.build(state_, contacts_, tasks_, constraints_, ws.qp,
                                         ws.eliminate ? &ws.elimination : nullptr, &levels);
  for (int k = 0; k < num_levels_; ++k) ws.levels[k].priority = level_priority_[k];
  const auto t1 = Clock::now();
  if (Solution* conflict = start_solution(ws, micros(t0, t1))) return *conflict;
  // The user's numbers reach the levels' rows (references, weights) and the hard rows.
  input_error_ = true;
  const QpProblem& qp = ws.qp;
  double sum = qp.A.sum() + qp.b.sum() + qp.C.sum(), magnitude = 0;
  for (int k = 0; k < num_levels_; ++k) {
    const HierarchyLevel& l = ws.levels[k];
    sum += l.E.sum() + l.e.sum() + l.D.sum() + l.slack_weight.sum();
    magnitude = std::max({magnitude, max_abs(l.E), max_abs(l.e), max_abs(l.slack_weight)});
    for (int i = 0; i < l.in_rows(); ++i)
      if (std::isnan(l.lower[i]) || std::isnan(l.upper[i]) || l.lower[i] > l.upper[i])
        return fail(ws, SolveStatus::NumericalError, "an inequality task's band is NaN or empty at level " +
                                                         std::to_string(l.priority));
  }
  if (!std::isfinite(sum))
    return fail(ws, SolveStatus::NumericalError, "the hierarchy has non-finite entries (check task references)");
  if (magnitude * magnitude > kMaxQpEntry)
    return fail(ws, SolveStatus::NumericalError,
                "the hierarchy is badly scaled (an entry of " + std::to_string(magnitude) +
                    "; check the gains, weights and references)");
  input_error_ = false;

  if (!ws.hierarchy_solver) ws.hierarchy_solver = std::make_unique<HierarchySolver>(settings_.solver);
  ws.hierarchy_solver->set_tolerance(settings_.hierarchy_tolerance);
  VectorXd& x = in_z ? ws.z_result.y : ws.result.y;
  const QpStatus status = ws.hierarchy_solver->solve(qp, ws.levels, num_levels_, x, sol.levels);
  sol.timings.solve = micros(t1, Clock::now());
  for (const LevelReport& r : sol.levels) sol.iterations += r.iterations;
  if (status != QpStatus::Solved)
    return fail(ws, status == QpStatus::Infeasible ? SolveStatus::Infeasible : SolveStatus::NumericalError,
                std::string("hierarchy: the hard constraints' QP ") + to_string(status) + " (solver " +
                    settings_.solver + ", " + std::to_string(qp.n()) + " variables)");
  if (in_z) ws.elimination.expand(x, ws.result.y);
  const std::string violation = check_solution(ws.formulation.equality_matrix(), ws.formulation.equality_vector(),
                                               ws.result.y, qp, x, ws.eq_residual, ws.in_values);
  if (!violation.empty()) return fail(ws, SolveStatus::NumericalError, "hierarchy: " + violation);
  // Active rows (active_constraints()): those at a bound.
  ws.result.active.resize(qp.n_in());
  for (int i = 0; i < qp.n_in(); ++i) {
    const double v = ws.in_values[i], tol = 1e-9 * (1.0 + std::abs(v));
    ws.result.active[i] = v <= qp.l[i] + tol ? -1 : v >= qp.u[i] - tol ? 1 : 0;
  }
  ws.formulation.recover(ws.result.y, state_, contacts_, sol.qdd, sol.tau, sol.f);
  if (!sol.tau.allFinite()) return fail(ws, SolveStatus::NumericalError, "non-finite torques");
  sol.status = SolveStatus::Solved;
  sol.message.clear();
  return sol;
}

}  // namespace wbid
