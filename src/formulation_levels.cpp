// The hierarchical build: each task's rows into its priority level, in the QP's variables.
#include <algorithm>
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
  // Each level's rows, the tasks' √weight folded in, stacked in y (the QP's variables without
  // the leg elimination) and reduced to z once per level and kind (one product, not one per task).
  const int ny = num_variables(robot, nf);
  int most = 0;
  for (int k = 0; k < levels.count; ++k) most = std::max({most, level_eq_[k], level_in_[k]});
  if (elim_) detail::reserve(mapped_y_, most, ny);
  detail::reserve(offset_, most);
  for (int k = 0; k < levels.count; ++k) {
    HierarchyLevel& level = out[k];
    for (const bool inequality : {false, true}) {
      const int total = inequality ? level_in_[k] : level_eq_[k];
      if (total == 0) continue;
      MatrixXd& dst = inequality ? level.D : level.E;
      auto c = offset_.head(total);
      int at = 0;
      for (size_t i = 0; i < tasks.size(); ++i) {
        const LinearRows* rows = task_rows_[i];
        if (!rows || level_of[i] != k || tasks[i]->is_inequality() != inequality) continue;
        const int r = rows->rows();
        const double w = tasks[i]->weight() * rows->weight_scale;
        // w ‖rows·y − b‖² = ‖√w (E x + c − b)‖²; a band keeps its rows (its violation weighs w).
        const double s = inequality ? 1.0 : std::sqrt(w);
        auto block = elim_ ? mapped_y_.block(at, 0, r, ny) : dst.middleRows(at, r);
        map_rows(*rows, state, contacts, block, c.segment(at, r), s);
        at += r;
      }
      if (elim_) elim_->to_reduced(mapped_y_.topRows(total), dst, c);
      at = 0;
      for (size_t i = 0; i < tasks.size(); ++i) {
        const LinearRows* rows = task_rows_[i];
        if (!rows || level_of[i] != k || tasks[i]->is_inequality() != inequality) continue;
        const int r = rows->rows();
        const double w = tasks[i]->weight() * rows->weight_scale;
        if (inequality) {
          level.lower.segment(at, r) = rows->lower - c.segment(at, r);
          level.upper.segment(at, r) = rows->upper - c.segment(at, r);
          level.slack_weight.segment(at, r).setConstant(w);
        } else {
          level.e.segment(at, r) = std::sqrt(w) * rows->b() - c.segment(at, r);
        }
        at += r;
      }
    }
  }
}

}  // namespace wbid
