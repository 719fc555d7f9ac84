// The hierarchical build: each task's rows into its priority level, in the QP's variables.
#include <cmath>

#include "reserve.hpp"
#include "wbid/formulation.hpp"
#include "wbid/robot_state.hpp"

namespace wbid {

void Formulation::build_levels(const RobotState& state, const ContactSet& contacts,
                               const std::vector<std::shared_ptr<Task>>& tasks, const TaskLevels& levels,
                               int n) {
  const RobotModel& robot = state.robot();
  const int nv = robot.nv(), na = robot.na(), nf = contacts.nf();
  const std::vector<int>& level_of = *levels.level_of_task;
  std::vector<HierarchyLevel>& out = *levels.levels;
  level_eq_.assign(levels.count, 0);  // (sized once: no allocation while the count holds)
  level_in_.assign(levels.count, 0);
  task_rows_.resize(tasks.size());
  // The rows first: their numbers size the levels.
  for (size_t i = 0; i < tasks.size(); ++i) {
    task_rows_[i] = nullptr;
    if (tasks[i]->weight() == 0.0 || level_of[i] < 0) continue;
    LinearRows& rows = rows_of(tasks[i].get());
    tasks[i]->compute(state, contacts, rows);
    rows.check_shape(tasks[i]->name(), nv, na, nf);
    task_rows_[i] = &rows;
    (tasks[i]->is_inequality() ? level_in_ : level_eq_)[level_of[i]] += rows.rows();
  }
  for (int k = 0; k < levels.count; ++k) out[k].resize(level_eq_[k], level_in_[k], n);
  level_eq_.assign(levels.count, 0);  // now the next free row of each level
  level_in_.assign(levels.count, 0);
  for (size_t i = 0; i < tasks.size(); ++i) {
    const LinearRows* rows = task_rows_[i];
    if (!rows) continue;
    HierarchyLevel& level = out[level_of[i]];
    const int r = rows->rows();
    const double w = tasks[i]->weight() * rows->weight_scale;
    detail::reserve(offset_, r);
    auto c = offset_.head(r);
    if (tasks[i]->is_inequality()) {
      // lower <= rows·y <= upper, rows·y = D x + c; its violation weighs w per row.
      int& at = level_in_[level_of[i]];
      map_rows_to_qp(*rows, state, contacts, level.D.middleRows(at, r), c);
      level.lower.segment(at, r) = rows->lower - c;
      level.upper.segment(at, r) = rows->upper - c;
      level.slack_weight.segment(at, r).setConstant(w);
      at += r;
    } else {
      // w ‖rows·y − b‖² = ‖√w (E x + c − b)‖².
      int& at = level_eq_[level_of[i]];
      auto E = level.E.middleRows(at, r);
      map_rows_to_qp(*rows, state, contacts, E, c);
      const double s = std::sqrt(w);
      E *= s;
      level.e.segment(at, r) = s * (rows->b() - c);
      at += r;
    }
  }
}

}  // namespace wbid
