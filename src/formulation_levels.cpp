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
  // the leg elimination): every level's and kind's one after the other, then reduced to z by one
  // product for them all (a product per level and kind cost 4× more: small GEMMs are mostly
  // packing).
  const int ny = num_variables(robot, nf);
  int total = 0;
  for (int k = 0; k < levels.count; ++k) total += level_eq_[k] + level_in_[k];
  if (elim_) {
    detail::reserve(mapped_y_, total, ny);
    detail::reserve(stacked_z_, total, n);
  }
  detail::reserve(offset_, total);
  // pass 1: the rows in y (or directly in the level's matrix without elimination)
  int at = 0;
  for (int k = 0; k < levels.count; ++k) {
    HierarchyLevel& level = out[k];
    for (const bool inequality : {false, true}) {
      int in_level = 0;
      for (size_t i = 0; i < tasks.size(); ++i) {
        const LinearRows* rows = task_rows_[i];
        if (!rows || level_of[i] != k || tasks[i]->is_inequality() != inequality) continue;
        const int r = rows->rows();
        const double w = tasks[i]->weight() * rows->weight_scale;
        // w ‖rows·y − b‖² = ‖√w (E x + c − b)‖²; a band keeps its rows (its violation weighs w).
        const double s = inequality ? 1.0 : std::sqrt(w);
        MatrixXd& dst = inequality ? level.D : level.E;
        auto block = elim_ ? mapped_y_.block(at, 0, r, ny) : dst.middleRows(in_level, r);
        map_rows(*rows, state, contacts, block, offset_.segment(at, r), s);
        at += r;
        in_level += r;
      }
    }
  }
  if (elim_ && total > 0) elim_->to_reduced(mapped_y_.topRows(total), stacked_z_.topRows(total), offset_.head(total));
  // pass 2: the reduced rows into their levels, the targets and bands less the offsets
  at = 0;
  for (int k = 0; k < levels.count; ++k) {
    HierarchyLevel& level = out[k];
    for (const bool inequality : {false, true}) {
      const int rows_k = inequality ? level_in_[k] : level_eq_[k];
      if (elim_ && rows_k > 0) (inequality ? level.D : level.E) = stacked_z_.middleRows(at, rows_k);
      int in_level = 0;
      for (size_t i = 0; i < tasks.size(); ++i) {
        const LinearRows* rows = task_rows_[i];
        if (!rows || level_of[i] != k || tasks[i]->is_inequality() != inequality) continue;
        const int r = rows->rows();
        const double w = tasks[i]->weight() * rows->weight_scale;
        const auto c = offset_.segment(at + in_level, r);
        if (inequality) {
          level.lower.segment(in_level, r) = rows->lower - c;
          level.upper.segment(in_level, r) = rows->upper - c;
          level.slack_weight.segment(in_level, r).setConstant(w);
        } else {
          level.e.segment(in_level, r) = std::sqrt(w) * rows->b() - c;
        }
        in_level += r;
      }
      at += rows_k;
    }
  }
}

}  // namespace wbid
