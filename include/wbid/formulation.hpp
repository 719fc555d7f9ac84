#pragma once
// Formulation: turns tasks, contacts and constraints into one dense QP.
//  Full:    y = (q̈, τ, f); equalities M q̈ + h = Sᵀ τ + J_fᵀ f (nv rows) and the contacts' J q̈ = rhs.
//  Reduced: y = (q̈, f); equalities: the floating-base rows of the dynamics (Newton–Euler, 6 rows;
//           none for a fixed base) and the contacts. τ = M_j q̈ + h_j − J_fjᵀ f is substituted in
//           every row that involves τ (torque tasks, torque limits) and recovered afterwards.
// Both give the same solution: the reduced one is the full one with τ eliminated.
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "wbid/constraints/constraint.hpp"
#include "wbid/contact_elimination.hpp"
#include "wbid/contacts/contact.hpp"
#include "wbid/hierarchy.hpp"
#include "wbid/solvers/qp_problem.hpp"
#include "wbid/tasks/task.hpp"

namespace wbid {

enum class FormulationType { Full, Reduced };

/// Where the tasks go in a hierarchical build: task i into levels[level_of_task[i]] (−1: none).
struct TaskLevels {
  const std::vector<int>* level_of_task = nullptr;
  std::vector<HierarchyLevel>* levels = nullptr;
  int count = 0;
};

/// A range of rows of the QP and where they come from, for reports (no strings: no allocation).
struct RowBlock {
  const char* kind = "";  // "constraint" or "friction"
  int start = 0, size = 0;
  const Constraint* constraint = nullptr;
  const Contact* contact = nullptr;
  /// The constraint's name, or "friction:<contact name>".
  std::string name() const;
};

class Formulation {
 public:
  explicit Formulation(FormulationType type) : type_(type) {}
  FormulationType type() const { return type_; }

  /// Builds the QP for the current state (the contacts must be computed). With an `elimination`
  /// that can factor this tick's equalities, the QP is in its free variables z (no equality,
  /// y = expand(z)); returns whether it is. With `levels`, the QP holds the hard constraints
  /// only (H = 0, g = 0) and each task's rows go to its level, in the QP's variables.
  bool build(const RobotState& state, const ContactSet& contacts,
             const std::vector<std::shared_ptr<Task>>& tasks,
             const std::vector<std::shared_ptr<Constraint>>& constraints, QpProblem& qp,
             ContactElimination* elimination = nullptr, const TaskLevels* levels = nullptr);
  /// The equalities A y = b of the last build (in y, also when the QP is in z).
  const MatrixXd& equality_matrix() const { return eq_A_; }
  const VectorXd& equality_vector() const { return eq_b_; }
  /// Splits the solution y into q̈, τ, f.
  void recover(const VectorXd& y, const RobotState& state, const ContactSet& contacts,
               VectorXd& qdd, VectorXd& tau, VectorXd& f) const;

  int num_variables(const RobotModel& robot, int nf) const;
  const std::vector<RowBlock>& inequality_blocks() const { return in_blocks_; }


 private:
  /// Writes `scale` × rows (q̈, τ, f blocks) into the QP's variables; `offset` receives the
  /// constant term that the τ substitution adds (scale · (rows · y) + offset).
  void map_rows(const LinearRows& rows, const RobotState& state, const ContactSet& contacts,
                Eigen::Ref<MatrixXd> out, Eigen::Ref<VectorXd> offset, double scale = 1.0);
  /// map_rows, then into z when the QP is in z.
  void map_rows_to_qp(const LinearRows& rows, const RobotState& state, const ContactSet& contacts,
                      Eigen::Ref<MatrixXd> out, Eigen::Ref<VectorXd> offset);
  void add_cost(const LinearRows& rows, double weight, const RobotState& state,
                const ContactSet& contacts, QpProblem& qp);
  /// Unit rows that go on the QP's diagonal (not τ rows of the reduced formulation).
  bool is_diagonal_cost(const LinearRows& rows) const;
  /// Dense rows on the forces alone (force regularisation, friction margin): added to the force
  /// block of the QP directly.
  bool is_force_cost(const LinearRows& rows) const;
  void add_force_cost(const LinearRows& rows, double weight, const RobotState& state,
                      const ContactSet& contacts, QpProblem& qp);
  LinearRows& rows_of(const Task* task);
  /// The weighted problem's costs (build without levels).
  void build_costs(const RobotState& state, const ContactSet& contacts,
                   const std::vector<std::shared_ptr<Task>>& tasks, QpProblem& qp);
  /// The levels' rows (build with levels; formulation_levels.cpp).
  void build_levels(const RobotState& state, const ContactSet& contacts,
                    const std::vector<std::shared_ptr<Task>>& tasks, const TaskLevels& levels, int n);
  /// Forgets the rows of tasks no longer in the list.
  void forget_gone_tasks(const std::vector<std::shared_ptr<Task>>& tasks);
  /// The Gram of the stacked rows (in z: reduced first, with the basic variables' unit rows).
  void add_stacked_costs(QpProblem& qp);
  void stack_force_jacobian(const RobotState& state, const ContactSet& contacts);

  FormulationType type_;
  /// Weight of the actuated dynamics rows added to the cost of the full formulation: zero on the
  /// feasible set, it makes the Hessian positive definite in τ (dual active-set solvers need it).
  double dynamics_weight_ = 1e-3;
  // Rows per task (by identity: a task added or removed elsewhere in the list does not reshape
  // the others' buffers; a deque keeps them in place), and this build's, in task order.
  std::deque<std::pair<const Task*, LinearRows>> rows_by_task_;
  std::vector<const LinearRows*> task_rows_;  // nullptr: weight 0
  LinearRows dynamics_rows_;
  MatrixXd mapped_y_, JfT_, eq_A_;  // JfT_: the contacts' force Jacobians, transposed (nv x nf)
  MatrixXd stacked_z_;               // the levels' rows reduced to z, stacked (build_levels)
  VectorXd offset_, eq_b_;
  VectorXd basic_weight_, basic_linear_;  // per basic variable: Σ 2w, Σ 2w (y0 − b)
  MatrixXd stack_, stack_z_;               // dense cost rows × √(2w), in y and in z
  VectorXd stack_offset_;
  int stacked_ = 0;
  ContactElimination* elim_ = nullptr;  // during a build in z
  std::vector<LinearRows> constraint_rows_;
  std::vector<RowBlock> in_blocks_;
  std::vector<int> level_eq_, level_in_;  // rows per level of a hierarchical build
};

}  // namespace wbid
