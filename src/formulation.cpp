#include "wbid/formulation.hpp"

#include <algorithm>
#include <cmath>

#include "reserve.hpp"
#include "wbid/robot_state.hpp"

namespace wbid {

using detail::reserve;

namespace {
/// Column of the force variables in y.
int force_offset(FormulationType type, const RobotModel& robot) {
  return type == FormulationType::Full ? robot.nv() + robot.na() : robot.nv();
}

/// Lower triangle of H += w AᵀA and g += w Aᵀ c. For the small QPs here a plain loop over column
/// dot products beats Eigen's blocked rank update, whose per-call overhead dominates.
void add_gram(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const VectorXd>& c, double w,
              QpProblem& qp) {
  const Eigen::Index n = A.cols();
  if (n > 16) {
    qp.H.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose(), w);
    qp.g.noalias() += w * A.transpose() * c;
    return;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto aj = A.col(j);
    if (aj.isZero(0.0)) continue;  // a column this task does not touch
    qp.g[j] += w * aj.dot(c);
    for (Eigen::Index i = j; i < n; ++i) qp.H(i, j) += w * A.col(i).dot(aj);
  }
}
}  // namespace

std::string RowBlock::name() const {
  if (constraint) return constraint->name();
  if (contact) return std::string(kind) + ":" + contact->name();
  return kind;
}

int Formulation::num_variables(const RobotModel& robot, int nf) const {
  return force_offset(type_, robot) + nf;
}

void Formulation::stack_force_jacobian(const RobotState& state, const ContactSet& contacts) {
  JfT_.resize(state.robot().nv(), contacts.nf());
  for (int i = 0; i < contacts.size(); ++i)
    JfT_.middleCols(contacts.offset(i), contacts[i].force_dim()) = contacts[i].force_jacobian().transpose();
}

void Formulation::map_rows(const LinearRows& rows, const RobotState& state,
                           const ContactSet& contacts, Eigen::Ref<MatrixXd> out,
                           Eigen::Ref<VectorXd> offset, double scale) {
  const RobotModel& robot = state.robot();
  const int nv = robot.nv(), na = robot.na(), nf = contacts.nf();
  const int f0 = force_offset(type_, robot);
  if (rows.is_selection() && rows.selection_block == LinearRows::Selection::Tau &&
      type_ == FormulationType::Reduced && rows.rows() == na &&
      (rows.selection.array() == Eigen::VectorXi::LinSpaced(na, 0, na - 1).array()).all()) {
    // Every τ in order (torque limits): the actuated rows of the dynamics as blocks.
    out.leftCols(nv) = scale * state.M().bottomRows(na);  // (reduced: f0 = nv)
    if (nf > 0) out.middleCols(f0, nf) = -scale * JfT_.bottomRows(na);
    offset = scale * state.h().tail(na);
    return;
  }
  offset.setZero();
  if (rows.is_selection()) {
    out.setZero();
    const bool tau = rows.selection_block == LinearRows::Selection::Tau;
    const int col0 = rows.selection_block == LinearRows::Selection::F ? f0 : tau ? nv : 0;
    for (int i = 0; i < rows.rows(); ++i) {
      const int j = rows.selection[i];
      if (j < 0) continue;
      if (!tau || type_ == FormulationType::Full) {
        out(i, col0 + j) = scale;
      } else {  // reduced: τ_j = M_j q̈ + h_j − J_fjᵀ f, row j of the actuated dynamics
        const int k = robot.base_dofs() + j;
        out.row(i).head(nv) = scale * state.M().row(k);
        if (nf > 0) out.row(i).segment(f0, nf) = -scale * JfT_.row(k);
        offset[i] = scale * state.h()[k];
      }
    }
    return;
  }
  // Dense rows: every block written, scaled (an absent one as zeros), in one pass.
  if (rows.A_qdd.cols())
    out.leftCols(nv) = scale * rows.A_qdd;
  else
    out.leftCols(nv).setZero();
  if (f0 > nv) {  // full: the τ columns
    if (rows.A_tau.cols())
      out.middleCols(nv, na) = scale * rows.A_tau;
    else
      out.middleCols(nv, na).setZero();
  }
  if (rows.A_f.cols())
    out.middleCols(f0, nf) = scale * rows.A_f;
  else
    out.middleCols(f0, nf).setZero();
  if (!rows.A_tau.cols() || type_ == FormulationType::Full) return;
  // Reduced: τ = M_j q̈ + h_j − J_fjᵀ f (the actuated rows of the dynamics).
  out.leftCols(nv).noalias() += scale * rows.A_tau * state.M().bottomRows(na);
  if (nf > 0) out.middleCols(f0, nf).noalias() -= scale * rows.A_tau * JfT_.bottomRows(na);
  offset.noalias() = scale * rows.A_tau * state.h().tail(na);
}

void Formulation::map_rows_to_qp(const LinearRows& rows, const RobotState& state,
                                 const ContactSet& contacts, Eigen::Ref<MatrixXd> out,
                                 Eigen::Ref<VectorXd> offset) {
  if (!elim_) return map_rows(rows, state, contacts, out, offset);
  const int r = rows.rows();
  reserve(mapped_y_, r, num_variables(state.robot(), contacts.nf()));
  auto Ay = mapped_y_.topRows(r);
  map_rows(rows, state, contacts, Ay, offset);
  elim_->to_reduced(Ay, out, offset);
}

void Formulation::add_cost(const LinearRows& rows, double weight, const RobotState& state,
                           const ContactSet& contacts, QpProblem& qp) {
  const int r = rows.rows();
  if (r == 0 || weight == 0.0) return;
  if (is_diagonal_cost(rows)) {
    // Unit rows w (y_j − b)²: the diagonal for a variable of the QP; for a basic variable
    // y_j = y0 + x z, gathered per variable for add_stacked_costs.
    const bool tau_rows = rows.selection_block == LinearRows::Selection::Tau;
    const int col0 = rows.selection_block == LinearRows::Selection::F ? force_offset(type_, state.robot())
                     : tau_rows                                        ? state.robot().nv()
                                                                       : 0;
    for (int i = 0; i < r; ++i) {
      if (rows.selection[i] < 0) continue;
      const int j = col0 + rows.selection[i];
      const int zc = elim_ ? elim_->z_index(j) : j;
      if (zc >= 0) {
        qp.H(zc, zc) += 2.0 * weight;
        qp.g[zc] -= 2.0 * weight * rows.lower[i];
        continue;
      }
      const int b = elim_->basic_index(j);
      basic_weight_[b] += 2.0 * weight;
      basic_linear_[b] += 2.0 * weight * (elim_->yB0()[b] - rows.lower[i]);
    }
    return;
  }
  if (is_force_cost(rows)) return add_force_cost(rows, weight, state, contacts, qp);
  // Dense rows: stacked, scaled by √(2w), for one reduction to z and one Gram in build.
  auto A = stack_.middleRows(stacked_, r);
  auto c = stack_offset_.segment(stacked_, r);
  const double s = std::sqrt(2.0 * weight);
  map_rows(rows, state, contacts, A, c, s);
  c.noalias() -= s * rows.b();
  stacked_ += r;
}

LinearRows& Formulation::rows_of(const Task* task) {
  for (auto& [t, rows] : rows_by_task_)
    if (t == task) return rows;
  return rows_by_task_.emplace_back(task, LinearRows{}).second;
}

bool Formulation::is_diagonal_cost(const LinearRows& rows) const {
  return rows.is_selection() &&
         !(rows.selection_block == LinearRows::Selection::Tau && type_ == FormulationType::Reduced);
}

bool Formulation::is_force_cost(const LinearRows& rows) const {
  return !rows.is_selection() && rows.A_qdd.cols() == 0 && rows.A_tau.cols() == 0 && rows.A_f.cols() > 0;
}

void Formulation::add_force_cost(const LinearRows& rows, double weight, const RobotState& state,
                                 const ContactSet& contacts, QpProblem& qp) {
  // Rows on the forces only: every force is a variable of the QP (in z too, where f comes
  // last), so w ‖A_f f − b‖² goes straight into the force block of H and g, skipping the
  // reduction to z and the Gram over all the variables.
  const int nf = contacts.nf();
  if (nf == 0) return;
  const int f0 = force_offset(type_, state.robot());
  const int f0_qp = elim_ ? elim_->z_index(f0) : f0;
  const auto& A = rows.A_f;
  const double w = 2.0 * weight;
  for (int j = 0; j < nf; ++j) {
    const auto aj = A.col(j);
    if (aj.isZero(0.0)) continue;
    qp.g[f0_qp + j] -= w * aj.dot(rows.lower);
    for (int i = j; i < nf; ++i) qp.H(f0_qp + i, f0_qp + j) += w * A.col(i).dot(aj);
  }
}

void Formulation::add_stacked_costs(QpProblem& qp) {
  // ‖A y + c‖² = yᵀ AᵀA y + 2 cᵀ A y + const, halved for ½ yᵀ H y + gᵀ y (the rows carry √(2w)).
  int k = stacked_;
  if (!elim_) {
    if (k > 0) add_gram(stack_.topRows(k), stack_offset_.head(k), 1.0, qp);
    return;
  }
  if (k > 0) {
    elim_->to_reduced(stack_.topRows(k), stack_z_.topRows(k), stack_offset_.head(k));
    add_gram(stack_z_.topRows(k), stack_offset_.head(k), 1.0, qp);
  }
  elim_->add_basic_costs(basic_weight_, basic_linear_, qp.H, qp.g);
}

void Formulation::forget_gone_tasks(const std::vector<std::shared_ptr<Task>>& tasks) {
  if (rows_by_task_.size() <= 2 * tasks.size() + 8) return;
  auto gone = [&](const auto& entry) {
    for (const auto& t : tasks)
      if (t.get() == entry.first) return false;
    return true;
  };
  rows_by_task_.erase(std::remove_if(rows_by_task_.begin(), rows_by_task_.end(), gone), rows_by_task_.end());
}

void Formulation::build_costs(const RobotState& state, const ContactSet& contacts,
                              const std::vector<std::shared_ptr<Task>>& tasks, QpProblem& qp) {
  // The rows first (their sizes give the stack's), then added.
  const RobotModel& robot = state.robot();
  const int nv = robot.nv(), na = robot.na(), nf = contacts.nf();
  const int n = force_offset(type_, robot) + nf;
  task_rows_.resize(tasks.size());  // pointers; allocates only when the number of tasks grows
  const bool dynamics_cost = type_ == FormulationType::Full && na > 0 && dynamics_weight_ > 0;
  int dense = dynamics_cost ? na : 0;
  for (size_t i = 0; i < tasks.size(); ++i) {
    task_rows_[i] = nullptr;
    // (Inequality tasks belong to the hierarchy; the relaxed fallback goes without them.)
    if (tasks[i]->weight() == 0.0 || tasks[i]->is_inequality()) continue;
    LinearRows& rows = rows_of(tasks[i].get());
    tasks[i]->compute(state, contacts, rows);
    rows.check_shape(tasks[i]->name(), nv, na, nf);
    task_rows_[i] = &rows;
    if (!is_diagonal_cost(*task_rows_[i]) && !is_force_cost(*task_rows_[i])) dense += task_rows_[i]->rows();
  }
  const int n_basic = elim_ ? elim_->num_basic() : 0;
  reserve(stack_, dense, n);
  reserve(stack_offset_, dense);
  if (elim_) {
    reserve(stack_z_, dense, elim_->nz());
    basic_weight_.setZero(n_basic);
    basic_linear_.setZero(n_basic);
  }
  stacked_ = 0;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (task_rows_[i])
      add_cost(*task_rows_[i], tasks[i]->weight() * task_rows_[i]->weight_scale, state, contacts, qp);
  if (dynamics_cost) {
    LinearRows& rows = dynamics_rows_;
    rows.resize(na, nv, na, nf);
    rows.A_qdd = state.M().bottomRows(na);
    rows.A_tau.diagonal().setConstant(-1.0);
    if (nf > 0) rows.A_f = -JfT_.bottomRows(na);
    rows.lower = -state.h().tail(na);
    rows.upper = rows.lower;
    add_cost(rows, dynamics_weight_, state, contacts, qp);
  }
  add_stacked_costs(qp);
  qp.H.triangularView<Eigen::StrictlyUpper>() = qp.H.transpose();
}

bool Formulation::build(const RobotState& state, const ContactSet& contacts,
                        const std::vector<std::shared_ptr<Task>>& tasks,
                        const std::vector<std::shared_ptr<Constraint>>& constraints, QpProblem& qp,
                        ContactElimination* elimination, const TaskLevels* levels) {
  const RobotModel& robot = state.robot();
  const int nv = robot.nv(), na = robot.na(), nb = robot.base_dofs(), nf = contacts.nf();
  const int f0 = force_offset(type_, robot);
  const int n = f0 + nf;
  stack_force_jacobian(state, contacts);

  // Constraint rows first: their sizes give the number of inequalities.
  if (constraint_rows_.size() < constraints.size()) constraint_rows_.resize(constraints.size());
  int n_in = 0;
  for (size_t i = 0; i < constraints.size(); ++i) {
    if (!constraints[i]->enabled()) continue;
    constraints[i]->compute(state, contacts, constraint_rows_[i]);
    constraint_rows_[i].check_shape(constraints[i]->name(), nv, na, nf);
    n_in += constraint_rows_[i].rows();
  }
  for (int i = 0; i < contacts.size(); ++i) n_in += contacts[i].inequality_rows();
  const int n_dyn = type_ == FormulationType::Full ? nv : nb;
  const int n_eq = n_dyn + contacts.motion_rows();

  // Equalities in y: dynamics, then contacts (every block written: no zeroing of the whole).
  eq_A_.resize(n_eq, n);
  eq_b_.resize(n_eq);
  // M q̈ − Sᵀ τ − J_fᵀ f = −h, all rows (full) or the base rows (reduced).
  eq_A_.block(0, 0, n_dyn, nv) = state.M().topRows(n_dyn);
  if (nf > 0) eq_A_.block(0, f0, n_dyn, nf) = -JfT_.topRows(n_dyn);
  if (nf > 0) eq_A_.block(n_dyn, f0, n_eq - n_dyn, nf).setZero();
  if (type_ == FormulationType::Full) {
    eq_A_.middleCols(nv, na).setZero();
    eq_A_.block(nb, nv, na, na).diagonal().setConstant(-1.0);
  }
  eq_b_.head(n_dyn) = -state.h().head(n_dyn);
  int row = n_dyn;
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    eq_A_.block(row, 0, c.motion_dim(), nv) = c.motion_jacobian();
    if (c.couples_force())
      eq_A_.block(row, f0 + contacts.offset(i), c.motion_dim(), c.force_dim()) = c.motion_force_matrix();
    eq_b_.segment(row, c.motion_dim()) = c.motion_rhs();
    row += c.motion_dim();
  }
  // In z when the equalities factor (then all of f is free: its columns come last in z).
  elim_ = elimination && elimination->factor(eq_A_, eq_b_) ? elimination : nullptr;
  const int f0_qp = elim_ ? f0 - n_eq : f0;
  qp.resize(elim_ ? elim_->nz() : n, elim_ ? 0 : n_eq, n_in);
  if (!elim_) {
    qp.A = eq_A_;
    qp.b = eq_b_;
  }

  forget_gone_tasks(tasks);
  if (levels)
    build_levels(state, contacts, tasks, *levels, qp.n());
  else
    build_costs(state, contacts, tasks, qp);

  // Inequalities: constraints, then friction cones.
  in_blocks_.clear();
  row = 0;
  for (size_t i = 0; i < constraints.size(); ++i) {
    if (!constraints[i]->enabled()) continue;
    const LinearRows& rows = constraint_rows_[i];
    const int r = rows.rows();
    in_blocks_.push_back({"constraint", row, r, constraints[i].get(), nullptr});
    reserve(offset_, r);
    auto c = offset_.head(r);
    map_rows_to_qp(rows, state, contacts, qp.C.middleRows(row, r), c);
    qp.l.segment(row, r) = rows.lower - c;
    qp.u.segment(row, r) = rows.upper - c;
    row += r;
  }
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    const int r = c.inequality_rows();
    in_blocks_.push_back({"friction", row, r, nullptr, &c});
    c.inequalities(qp.C.block(row, f0_qp + contacts.offset(i), r, c.force_dim()),
                   qp.l.segment(row, r), qp.u.segment(row, r));
    row += r;
  }
  const bool in_z = elim_ != nullptr;
  elim_ = nullptr;
  return in_z;
}

void Formulation::recover(const VectorXd& y, const RobotState& state, const ContactSet& contacts,
                          VectorXd& qdd, VectorXd& tau, VectorXd& f) const {
  const RobotModel& robot = state.robot();
  const int nv = robot.nv(), na = robot.na(), nf = contacts.nf();
  const int f0 = force_offset(type_, robot);
  qdd = y.head(nv);
  f = y.segment(f0, nf);
  if (type_ == FormulationType::Full) {
    tau = y.segment(nv, na);
  } else {
    tau.noalias() = state.M().bottomRows(na) * qdd;
    tau += state.h().tail(na);
    if (nf > 0) tau.noalias() -= JfT_.bottomRows(na) * f;
  }
}

}  // namespace wbid
