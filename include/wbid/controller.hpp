#pragma once
// Controller: the per-tick whole-body inverse dynamics. Each `step(q, v)` updates the dynamics,
// builds the QP of the tasks, contacts and constraints, solves it, and returns τ, q̈ and the
// contact forces. A failed solve returns status != Solved and zero (never NaN or stale) outputs.
// Tasks at several priorities (Task::priority), or inequality tasks, select the hierarchical
// solve (HierarchySolver): each level optimal over the optima of the levels above.
#include <memory>
#include <string>
#include <vector>

#include "wbid/constraints/joint_limits.hpp"
#include "wbid/constraints/torque_limits.hpp"
#include "wbid/contacts/contact.hpp"
#include "wbid/formulation.hpp"
#include "wbid/relaxation.hpp"
#include "wbid/robot_state.hpp"
#include "wbid/solvers/qp_solver.hpp"
#include "wbid/tasks/friction_margin.hpp"
#include "wbid/tasks/regularization_tasks.hpp"

namespace wbid {

struct ControllerSettings {
  FormulationType formulation = FormulationType::Reduced;
  /// A backend of available_solvers(); default "auto" (DAQP, eiquadprog as a fallback: AutoSolver).
  std::string solver = default_solver();
  /// Weight of ‖q̈‖² (0 disables; needs tasks on every direction then).
  double acceleration_regularization = 1e-6;
  /// Weight and kind of the force regularisation (0 disables). Dimensionless: the forces are
  /// measured in units of the robot's weight (ForceRegularization). 0.05 fixes the internal
  /// forces and lowers a CoM task's acceleration (weight 1, m/s²) by ≈ 1.3e-3 m/s² on four feet;
  /// 1e-8 … 1e-1 all work.
  double force_regularization = 0.05;
  ForceWeighting force_weighting = ForceWeighting::Identity;
  /// Weight of the FrictionMarginTask (0 disables): tangential forces shared in proportion to the
  /// normal ones, so no contact uses more of its friction cone than the motion needs.
  double friction_margin = 0.0;
  /// What is solved when the hard problem has no solution (Relaxation).
  RelaxationSettings relaxation;
  bool torque_limits = true;
  JointLimitSettings joint_limits;
  /// Reduced formulation on a legged robot: solve the dynamics and contact equalities leg by leg
  /// before the QP (see ContactElimination). The same solution, a smaller QP.
  bool eliminate_contacts = true;
  /// Solve first without the constraints (torque, joint and user limits; not the friction cones)
  /// and keep that solution when it satisfies them, else solve again with them: the same
  /// solution (the problem is convex), a smaller QP on the ticks where no limit binds. While a
  /// limit binds (it did at the last tick) the whole problem is solved at once.
  bool screen_constraints = true;
  /// Strict priorities: 0 keeps each level's equality rows at exactly their optimum (null-space
  /// elimination); > 0 keeps them within a band of ± tolerance × (1 + |value|) around it, so
  /// the levels below are not squeezed onto a face of the constraints that switches from tick to
  /// tick when a level cannot be met (their solution is continuous then; docs/hierarchy.md).
  double hierarchy_tolerance = 0.0;
};

/// Solved: the problem as stated. Relaxed: the hard problem had no solution; the relaxed one's
/// (Relaxation: joint limits, then contact accelerations give). Damping: even that failed;
/// τ = −damping q̇ within the torque limits, q̈ and f zero. The others: no command (zero outputs).
enum class SolveStatus { Solved, Infeasible, MaxIterations, NumericalError, NotSolved, Relaxed, Damping };
const char* to_string(SolveStatus status);

/// Wall times of the last step, in microseconds.
struct Timings {
  double update = 0, build = 0, solve = 0, total = 0;
};

struct ActiveConstraint {
  std::string block;   // e.g. "torque_limits", "joint_limits", "friction:lf_foot"
  std::string source;  // what binds, e.g. "velocity"
  int row = 0;         // row within the block (a joint index for joint/torque limits)
  bool upper = false;
};

struct Solution {
  SolveStatus status = SolveStatus::NotSolved;
  std::string message;
  VectorXd qdd, tau, f;  // f: stacked force variables of the active contacts
  int iterations = 0;
  double objective = 0;
  Timings timings;
  /// Per priority level of a hierarchical solve, highest first (empty for the weighted one).
  std::vector<LevelReport> levels;
  /// The problem as stated was solved.
  bool ok() const { return status == SolveStatus::Solved; }
  /// τ is a fresh command to send: Solved, Relaxed or Damping.
  bool has_command() const {
    return status == SolveStatus::Solved || status == SolveStatus::Relaxed || status == SolveStatus::Damping;
  }
};

class Controller {
 public:
  explicit Controller(const RobotModel& robot, const ControllerSettings& settings = {});
  ~Controller();

  const RobotModel& robot() const { return robot_; }
  const ControllerSettings& settings() const { return settings_; }
  void set_formulation(FormulationType type);
  void set_solver(const std::string& name);

  /// Throws std::invalid_argument for a null task, a duplicate name, a task built for another
  /// robot (Task::check_robot), or a ContactForceTask whose contact is not active.
  void add_task(std::shared_ptr<Task> task);
  /// Sets the task's priority (Task::set_priority) and adds it.
  void add_task(std::shared_ptr<Task> task, int priority);
  void remove_task(const std::string& name);
  bool has_task(const std::string& name) const;
  /// Throws std::invalid_argument for an unknown name.
  std::shared_ptr<Task> task(const std::string& name) const;
  std::vector<std::string> task_names() const;

  /// Adds a contact (its drift reference is taken at the next step unless set). Throws
  /// std::invalid_argument for a null contact, a duplicate name or a contact of another robot.
  /// A ContactForceTask on a removed contact stays in the controller and is void until the
  /// contact is added back (a load ramp).
  void add_contact(std::shared_ptr<Contact> contact);
  void remove_contact(const std::string& name);
  bool has_contact(const std::string& name) const { return contacts_.contains(name); }
  /// Throws std::invalid_argument for a name that is not an active contact.
  std::shared_ptr<Contact> contact(const std::string& name) const;
  const ContactSet& contacts() const { return contacts_; }

  void add_constraint(std::shared_ptr<Constraint> constraint);
  /// A measured external wrench w = [force; moment] (N, N m; world axes at the frame's origin) on
  /// `frame` joins the dynamics from the next update: M q̈ + h = Sᵀτ + J_cᵀ f + J_frameᵀ w (e.g. a
  /// load a hand carries, a push a force sensor reads). Setting a frame's wrench again replaces
  /// it. Throws std::invalid_argument for an unknown frame or a non-finite wrench.
  void set_external_wrench(const std::string& frame, const Vector6d& wrench);
  /// Removes every external wrench.
  void clear_external_wrenches() { external_wrenches_.clear(); }
  /// The wrench set on `frame` (zero if none).
  Vector6d external_wrench(const std::string& frame) const;
  TorqueLimits& torque_limits() { return *torque_limits_; }
  JointLimits& joint_limits() { return *joint_limits_; }
  ForceRegularization& force_regularization() { return *force_regularization_; }
  FrictionMarginTask& friction_margin() { return *friction_margin_; }

  /// update + solve. The reference stays valid until the next step or solve (which may return
  /// another object: one per set of contacts and screened / whole problem).
  const Solution& step(RefConstVector q, RefConstVector v);
  /// Validates the state (throws std::invalid_argument) and computes the dynamics.
  void update(RefConstVector q, RefConstVector v);
  /// Builds and solves the QP at the last updated state.
  const Solution& solve();

  const Solution& solution() const { return *solution_; }
  const RobotState& state() const { return state_; }
  /// The QP of the last solve: with screened limits, the QP without them on the ticks where its
  /// answer satisfied them (ControllerSettings::screen_constraints).
  const QpProblem& qp() const;
  FormulationType formulation() const { return settings_.formulation; }
  /// Net force (3) or wrench (6) of a contact in the last solution.
  VectorXd contact_force(const std::string& name) const;
  /// Inequality rows active in the last solution, named by their blocks.
  std::vector<ActiveConstraint> active_constraints() const;
  /// Whether the next solve is hierarchical: the tasks hold several priorities, or an
  /// inequality task. The regularisation tasks join the lowest level.
  bool hierarchical() const;
  /// The levels of the last hierarchical solve, in the QP's variables (see qp(); its H and g
  /// are zero then): what HierarchySolver solved.
  std::vector<HierarchyLevel> hierarchy_levels() const;

 private:
  /// Everything that depends on the set of active contacts and enabled constraints (sizes, the
  /// leg structure). One workspace per such set, made on first use: a contact switch to a set
  /// seen before allocates nothing.
  struct Workspace;
  int contact_inequality_rows() const;
  std::string contact_names_hint() const;
  std::string task_names_hint() const;
  Workspace* find_workspace(unsigned constraints_mask, bool relaxed = false, bool hierarchy = false);
  Workspace& workspace(unsigned constraints_mask, bool relaxed = false, bool hierarchy = false);  // found or made
  Solution& fail(Workspace& ws, SolveStatus status, const std::string& message);
  /// Resets the workspace's solution for a solve; the failed one when the joint limits conflict.
  Solution* start_solution(Workspace& ws, double build_time);
  /// The tick's end: the timings' update, the contacts' and the friction margin's memory.
  Solution& finish(Solution& sol);
  Solution& solve_qp();
  /// Builds and solves the QP of `ws` with `constraints`; checks and recovers the solution.
  Solution& solve_in(Workspace& ws, const std::vector<std::shared_ptr<Constraint>>& constraints);
  /// The relaxed problem (Relaxation) of this tick, or the damping mode if it fails too.
  Solution& solve_relaxed(unsigned constraints_mask, const std::string& why);
  Solution& damp(Workspace& ws, const std::string& why);
  /// The levels of this tick's tasks (task_level_, level_priority_); false for one level of
  /// equality tasks (the weighted problem).
  bool assign_levels();
  /// The hierarchical solve (controller_hierarchy.cpp).
  Solution& solve_hierarchy(unsigned constraints_mask);
  /// Whether the solution satisfies the enabled constraints (their rows computed this tick).
  bool satisfies_constraints(const Solution& sol) const;

  RobotModel robot_;
  ControllerSettings settings_;
  RobotState state_;
  ContactSet contacts_;
  std::vector<std::shared_ptr<Task>> tasks_;  // user tasks then regularisation
  std::vector<std::shared_ptr<Constraint>> constraints_;
  const std::vector<std::shared_ptr<Constraint>> no_constraints_;  // the screening pass
  std::vector<LinearRows> screened_rows_;                          // one per constraint
  // A constraint was active in the last whole solve (whatever its contact set: after a switch
  // the first tick may solve the whole QP once more than needed).
  bool limits_bind_ = false;
  std::shared_ptr<TorqueLimits> torque_limits_;
  std::shared_ptr<JointLimits> joint_limits_;
  std::shared_ptr<ForceRegularization> force_regularization_;
  std::shared_ptr<FrictionMarginTask> friction_margin_;
  std::shared_ptr<AccelerationRegularization> acceleration_regularization_;
  std::vector<std::unique_ptr<Workspace>> workspaces_;
  std::vector<std::unique_ptr<Workspace>> retired_;  // of an earlier formulation or solver
  void retire_workspaces();
  Workspace* current_ = nullptr;
  Solution no_solution_;
  const Solution* solution_ = &no_solution_;
  double update_time_ = 0;
  bool updated_ = false;
  struct ExternalWrench {
    int frame;
    Vector6d wrench;
  };
  std::vector<ExternalWrench> external_wrenches_;
  MatrixXd external_jacobian_;     // 6 x nv
  VectorXd external_force_;        // nv: J_frameᵀ w
  bool input_error_ = false;  // the last solve_in failed on the user's numbers (not relaxable)
  std::vector<int> task_level_, level_priority_;  // per task in tasks_; per level
  int num_levels_ = 0;
};

}  // namespace wbid
