#include "bindings.hpp"
#include "python_extensions.hpp"

namespace wbid::python {

void bind_controller(nb::module_& m) {
  nb::class_<Constraint, PyConstraint>(
      m, "Constraint",
      "Hard rows lower <= A y <= upper that the solution must satisfy (TorqueLimits, JointLimits, "
      "a user's); the relaxation lets all but the torque limits give. Derive from it in Python: "
      "Constraint(name) in its constructor and compute(self, state, contacts, rows) filling rows "
      "(wbid.LinearRows); wbid.PythonConstraint does that from an error and its Jacobian.")
      .def(nb::init<std::string>(), "name"_a,
           "For a Python subclass: its rows come from its compute(state, contacts, rows).")
      .def("compute_rows", &rows_at<Constraint>, "controller"_a,
           "The constraint's rows at the controller's current state (controller.update(q, v) first) "
           "and active contacts.")
      .def_prop_ro("name", &Constraint::name, "The constraint's name (unique in a controller).")
      .def_prop_rw("enabled", &Constraint::enabled, &Constraint::set_enabled,
                   "Whether its rows are in the problem (False: switched off).");
  nb::class_<TorqueLimits, Constraint>(m, "TorqueLimits", "tau_min <= tau <= tau_max (default: URDF effort).")
      .def("set_limits", &TorqueLimits::set_limits, "tau_min"_a, "tau_max"_a,
           "Sets the bounds (na each, N m, in the order of tau; tau_min <= tau_max, +-inf for none).")
      .def_prop_ro("tau_min", &TorqueLimits::tau_min, nb::rv_policy::copy,
                   "Lower torque bounds (na, N m; default minus the URDF effort limits).")
      .def_prop_ro("tau_max", &TorqueLimits::tau_max, nb::rv_policy::copy,
                   "Upper torque bounds (na, N m; default the URDF effort limits).");
  nb::class_<JointLimitSettings>(m, "JointLimitSettings",
                                 "Which joint limits are on, and the horizon dt (s) of the velocity and "
                                 "position limits.")
      .def(nb::init<>(), "All limits off, dt = 0.01 s.")
      .def("__init__",
           [](JointLimitSettings* s, bool acceleration, bool velocity, bool position, double dt) {
             new (s) JointLimitSettings{acceleration, velocity, position, dt};
           },
           "acceleration"_a = false, "velocity"_a = false, "position"_a = false, "dt"_a = 0.01,
           "Which limits are on, and the horizon dt (s, > 0) of the velocity and position limits.")
      .def_rw("acceleration", &JointLimitSettings::acceleration,
              "Bound |qdd| <= qdd_max (JointLimits.set_acceleration_limit; none by default).")
      .def_rw("velocity", &JointLimitSettings::velocity,
              "Bound the velocity after dt, |qd + dt qdd| <= v_max (URDF velocity limits by default).")
      .def_rw("position", &JointLimitSettings::position,
              "Bound the position after dt, q_min <= q + dt qd + dt^2 qdd / 2 <= q_max (URDF limits "
              "by default). While it binds it acts as a PD law of damping ratio 0.71: a joint arriving "
              "at speed v passes the limit by up to about 0.067 v dt (set the limits that much inside "
              "for a hard stop).")
      .def_rw("dt", &JointLimitSettings::dt, "Horizon (s, > 0) of the velocity and position limits.");
  nb::class_<JointLimits, Constraint>(
      m, "JointLimits",
      "Bounds on the actuated qdd from acceleration, velocity (qd + dt qdd) and position "
      "(q + dt qd + dt^2 qdd / 2) limits.")
      .def_prop_rw("settings", &JointLimits::settings, &JointLimits::set_settings,
                   nb::rv_policy::copy,
                   "The JointLimitSettings in use (a copy: assign settings to change them).")
      .def("set_acceleration_limit", &JointLimits::set_acceleration_limit, "qdd_max"_a,
           "Per-joint bounds |qdd| <= qdd_max (na, rad/s^2 or m/s^2, >= 0; inf: none, the default).")
      .def("set_velocity_limit", &JointLimits::set_velocity_limit, "v_max"_a,
           "Per-joint bounds |qd| <= v_max (na, rad/s or m/s, >= 0; default the URDF velocity limits).")
      .def("set_position_limits", &JointLimits::set_position_limits, "q_min"_a, "q_max"_a,
           "Per-joint position bounds (na each, rad or m; q_min <= q_max, +-inf for none; default "
           "the URDF limits).");

  nb::enum_<FormulationType>(m, "FormulationType",
                             "Full: y = (qdd, tau, f). Reduced: y = (qdd, f), tau recovered after.")
      .value("Full", FormulationType::Full)
      .value("Reduced", FormulationType::Reduced);
  nb::enum_<SolveStatus>(m, "SolveStatus",
                         "Outcome of a step: Solved (the problem as stated), Relaxed (the hard problem "
                         "had no solution, the relaxed one's), Damping (even that failed: tau = -damping "
                         "qd); the others (Infeasible, MaxIterations, NumericalError, NotSolved) give "
                         "no command and zero outputs.")
      .value("Solved", SolveStatus::Solved)
      .value("Infeasible", SolveStatus::Infeasible)
      .value("MaxIterations", SolveStatus::MaxIterations)
      .value("NumericalError", SolveStatus::NumericalError)
      .value("NotSolved", SolveStatus::NotSolved)
      .value("Relaxed", SolveStatus::Relaxed)
      .value("Damping", SolveStatus::Damping);

  nb::class_<RelaxationSettings>(
      m, "RelaxationSettings",
      "What is solved when the hard problem has no solution: joint-limit and user-constraint rows "
      "get slacks (weight constraint_weight), then the contacts' accelerations (contact_weight) "
      "give; dynamics, torque limits and friction cones stay hard. If even that fails: damping "
      "mode, tau = -damping qd within the torque limits.")
      .def(nb::init<>(), "Enabled, constraint_weight 1e4, contact_weight 1e6, damping 1.")
      .def_rw("enabled", &RelaxationSettings::enabled,
              "Solve the relaxed problem when the hard one fails (False: status Infeasible, zero outputs).")
      .def_rw("constraint_weight", &RelaxationSettings::constraint_weight,
              "Weight of the slacks on the joint-limit and user-constraint rows (in the rows' units, "
              "rad/s^2 for the joint limits).")
      .def_rw("contact_weight", &RelaxationSettings::contact_weight,
              "Weight of the contacts' acceleration residual (m/s^2, rad/s^2): heavier, so the feet give last.")
      .def_rw("damping", &RelaxationSettings::damping,
              "Gain of the damping mode, tau = -damping qd (N m s/rad per joint), within the torque limits.");

  nb::class_<ControllerSettings>(m, "ControllerSettings",
                                 "What a Controller is built with: formulation, QP backend, "
                                 "regularisation weights, limits, relaxation.")
      .def(nb::init<>(), "The defaults: Reduced formulation, default_solver(), torque limits on, "
                         "joint limits off, relaxation on.")
      .def_rw("formulation", &ControllerSettings::formulation,
              "FormulationType of the QP (default Reduced).")
      .def_rw("solver", &ControllerSettings::solver,
              "Name of the QP backend, one of available_solvers() (default: default_solver()).")
      .def_rw("acceleration_regularization", &ControllerSettings::acceleration_regularization,
              "Weight of ||qdd||^2 (default 1e-6; 0 disables it, then the tasks must cover every "
              "direction).")
      .def_rw("force_regularization", &ControllerSettings::force_regularization,
              "Weight of the force regularisation (default 0.05; 0 disables it), dimensionless: the "
              "forces are measured in units of the robot's weight.")
      .def_rw("force_weighting", &ControllerSettings::force_weighting,
              "ForceWeighting of the force regularisation (default Identity).")
      .def_rw("friction_margin", &ControllerSettings::friction_margin,
              "Weight of the friction-margin task (0: off): tangential forces shared in proportion "
              "to the normal ones.")
      .def_rw("relaxation", &ControllerSettings::relaxation,
              "RelaxationSettings: what is solved when the hard problem has no solution.")
      .def_rw("torque_limits", &ControllerSettings::torque_limits,
              "Enable the TorqueLimits constraint (default True: the URDF effort limits).")
      .def_rw("joint_limits", &ControllerSettings::joint_limits,
              "JointLimitSettings of the JointLimits constraint (default: all off).")
      .def_rw("hierarchy_tolerance", &ControllerSettings::hierarchy_tolerance,
              "Strict priorities: 0 keeps each level's equality rows at their optimum exactly; > 0 "
              "within +- tolerance (1 + |value|), so the levels below stay continuous when a level "
              "cannot be met.")
      .def_rw("eliminate_contacts", &ControllerSettings::eliminate_contacts,
              "Reduced formulation on legs: solve the equalities leg by leg before the QP.")
      .def_rw("screen_constraints", &ControllerSettings::screen_constraints,
              "Solve first without the limit constraints and keep that solution when it satisfies "
              "them (else solve with them): the same solution, a smaller QP when no limit binds.");

  nb::class_<Timings>(m, "Timings", "Wall times of the last step in microseconds.")
      .def_ro("update", &Timings::update, "Dynamics and kinematics update (us).")
      .def_ro("build", &Timings::build, "Building the QP of the tasks, contacts and constraints (us).")
      .def_ro("solve", &Timings::solve, "Solving the QP (us), every pass of the step included.")
      .def_ro("total", &Timings::total, "The whole step (us).")
      .def("__repr__", [](const Timings& t) {
        return "Timings(update=" + std::to_string(t.update) + ", build=" + std::to_string(t.build) +
               ", solve=" + std::to_string(t.solve) + ", total=" + std::to_string(t.total) + ")";
      });
  nb::class_<ActiveConstraint>(m, "ActiveConstraint",
                               "An inequality row active in the last solution "
                               "(Controller.active_constraints).")
      .def_ro("block", &ActiveConstraint::block,
              "Block of rows it belongs to, e.g. 'torque_limits', 'joint_limits' or 'friction:' and "
              "a contact's name.")
      .def_ro("source", &ActiveConstraint::source,
              "What binds the row, e.g. 'velocity' for a joint limit (empty when not reported).")
      .def_ro("row", &ActiveConstraint::row,
              "Row within the block (the joint's index in tau for joint and torque limits).")
      .def_ro("upper", &ActiveConstraint::upper, "True: the upper bound is active; False: the lower one.")
      .def("__repr__", [](const ActiveConstraint& a) {
        return "ActiveConstraint(" + a.block + (a.source.empty() ? "" : "/" + a.source) + ", row " +
               std::to_string(a.row) + (a.upper ? ", upper)" : ", lower)");
      });

  // Arrays are returned as copies: a later step must not change what the caller kept.
  nb::class_<Solution>(m, "Solution",
                       "Result of one step. ok: the problem as stated was solved; has_command: "
                       "tau is a fresh command (solved, relaxed or damping mode).")
      .def_prop_ro("status", [](const Solution& s) { return s.status; }, "SolveStatus of the step.")
      .def_prop_ro("ok", &Solution::ok, "The problem as stated was solved (status Solved).")
      .def_prop_ro("has_command", &Solution::has_command,
                   "tau is a fresh command to send: status Solved, Relaxed or Damping.")
      .def_prop_ro("message", [](const Solution& s) { return s.message; },
                   "Why the step failed or was relaxed (empty when solved).")
      .def_prop_ro("tau", [](const Solution& s) { return VectorXd(s.tau); }, "Actuated torques (na).")
      .def_prop_ro("qdd", [](const Solution& s) { return VectorXd(s.qdd); }, "Accelerations (nv).")
      .def_prop_ro("f", [](const Solution& s) { return VectorXd(s.f); },
                   "Stacked force variables of the active contacts (world axes).")
      .def_prop_ro("iterations", [](const Solution& s) { return s.iterations; },
                   "QP iterations (summed over the levels of a hierarchical solve).")
      .def_prop_ro("objective", [](const Solution& s) { return s.objective; },
                   "Objective value of the QP that was solved (0 for a hierarchical solve).")
      .def_prop_ro("timings", [](const Solution& s) { return s.timings; }, "Wall times of the step (Timings).")
      .def_prop_ro("levels", [](const Solution& s) { return s.levels; },
                   "Per priority level of a hierarchical solve, highest first (empty: weighted).");

  nb::class_<LevelReport>(m, "LevelReport",
                          "What a priority level achieved: residual = ||E x - e|| of its weighted "
                          "equality rows, violation = sqrt(sum w s^2) of its inequality rows, the "
                          "inequality rows active in its QP, iterations, time (us), solved.")
      .def_ro("priority", &LevelReport::priority, "Priority of the level (0: the highest).")
      .def_ro("residual", &LevelReport::residual,
              "||E x - e||: the norm of its weighted equality rows (the square root of their cost).")
      .def_ro("violation", &LevelReport::violation,
              "sqrt(sum w s^2): the weighted violation of its inequality rows.")
      .def_ro("active_rows", &LevelReport::active_rows,
              "Inequality rows active in its QP: the hard ones, those of the levels above and its own.")
      .def_ro("iterations", &LevelReport::iterations, "Iterations of the level's QP.")
      .def_ro("time", &LevelReport::time, "Wall time of the level (us).")
      .def_ro("solved", &LevelReport::solved,
              "Its QP was solved (False: the level kept the solution of the levels above).")
      .def("__repr__", [](const LevelReport& r) {
        return "LevelReport(priority=" + std::to_string(r.priority) + ", residual=" + std::to_string(r.residual) +
               ", violation=" + std::to_string(r.violation) + ", active_rows=" + std::to_string(r.active_rows) +
               ", time=" + std::to_string(r.time) + (r.solved ? ")" : ", not solved)");
      });
  nb::class_<HierarchyLevel>(m, "HierarchyLevel",
                             "One level's rows in the QP's variables x: cost ||E x - e||^2 + sum_i "
                             "slack_weight_i s_i^2, s the violation of lower <= D x <= upper.")
      .def(nb::init<>(), "An empty level (priority 0, no rows).")
      .def_rw("priority", &HierarchyLevel::priority, "Priority of the level (0: the highest).")
      .def_rw("E", &HierarchyLevel::E,
              "Equality rows (rows x n, the tasks' square-root weights folded in).")
      .def_rw("e", &HierarchyLevel::e, "Targets of the equality rows (size E.rows).")
      .def_rw("D", &HierarchyLevel::D, "Inequality rows (rows x n).")
      .def_rw("lower", &HierarchyLevel::lower, "Lower bounds of D x (-inf: none).")
      .def_rw("upper", &HierarchyLevel::upper, "Upper bounds of D x (inf: none).")
      .def_rw("slack_weight", &HierarchyLevel::slack_weight,
              "Weight of each inequality row's squared violation (size D.rows).");
  nb::class_<HierarchySolver>(m, "HierarchySolver",
                              "Strict priorities as a cascade of QPs over the hard constraints of a "
                              "QpProblem (its H and g ignored).")
      .def(nb::init<std::string>(), "solver"_a = default_solver(),
           "solver: a backend name of available_solvers() (one instance per level, warm-started).")
      .def_prop_rw("tolerance", &HierarchySolver::tolerance, &HierarchySolver::set_tolerance,
                   "0: the levels below keep a level's equality rows at their optimum exactly; > 0: "
                   "within +- tolerance (1 + |value|).")
      .def("solve",
           [](HierarchySolver& h, const QpProblem& hard, const std::vector<HierarchyLevel>& levels) {
             for (const auto& l : levels) {
               check_size("level E rows", l.e.size(), l.E.rows());
               check_size("level D rows", l.lower.size(), l.D.rows());
               check_size("level upper", l.lower.size(), l.upper.size());
               check_size("level slack_weight", l.lower.size(), l.slack_weight.size());
               if (l.E.rows()) check_size("level E columns", hard.n(), l.E.cols());
               if (l.D.rows()) check_size("level D columns", hard.n(), l.D.cols());
             }
             hard.check_sizes();
             // (Rows of zero columns are sized for the solver.)
             std::vector<HierarchyLevel> sized = levels;
             for (auto& l : sized) {
               if (!l.E.rows()) l.E.resize(0, hard.n());
               if (!l.D.rows()) l.D.resize(0, hard.n());
             }
             VectorXd x;
             std::vector<LevelReport> reports;
             const QpStatus status = h.solve(hard, sized, static_cast<int>(sized.size()), x, reports);
             return nb::make_tuple(status, x, reports);
           },
           "hard"_a, "levels"_a, "Returns (status, x, level reports).");

  nb::class_<QpProblem>(m, "QpProblem", "min 1/2 y^T H y + g^T y  s.t.  A y = b,  l <= C y <= u.")
      .def(nb::init<>(), "An empty problem (no variables); set its matrices and vectors.")
      .def_rw("H", &QpProblem::H, "Hessian (n x n, symmetric).")
      .def_rw("g", &QpProblem::g, "Linear term (n): its size is the number of variables.")
      .def_rw("A", &QpProblem::A, "Equality rows (n_eq x n).")
      .def_rw("b", &QpProblem::b, "Equality right-hand side (n_eq).")
      .def_rw("C", &QpProblem::C, "Inequality rows (n_in x n).")
      .def_rw("l", &QpProblem::l, "Lower bounds of C y (n_in; -inf: none).")
      .def_rw("u", &QpProblem::u, "Upper bounds of C y (n_in; inf: none).");
  nb::enum_<QpStatus>(m, "QpStatus",
                      "Outcome of a QP solve: Solved, Infeasible, MaxIterations or NumericalError.")
      .value("Solved", QpStatus::Solved)
      .value("Infeasible", QpStatus::Infeasible)
      .value("MaxIterations", QpStatus::MaxIterations)
      .value("NumericalError", QpStatus::NumericalError);
  nb::class_<QpResult>(m, "QpResult", "Result of QpSolver.solve.")
      .def(nb::init<>(), "An empty result (status NumericalError).")
      .def_ro("status", &QpResult::status, "QpStatus of the solve.")
      .def_prop_ro("y", [](const QpResult& r) { return VectorXd(r.y); }, "The solution (n).")
      .def_prop_ro("active", [](const QpResult& r) { return Eigen::VectorXi(r.active); },
                   "Per inequality row: -1 lower bound active, +1 upper bound active, 0 inactive.")
      .def_ro("iterations", &QpResult::iterations, "Iterations of the solver.")
      .def_ro("objective", &QpResult::objective, "1/2 y^T H y + g^T y at the solution.");
  nb::class_<QpSolver>(m, "QpSolver", "A dense QP backend, made by make_solver(name).")
      .def_prop_ro("name", &QpSolver::name, "The backend's name: 'eiquadprog', 'daqp' or 'auto'.")
      .def("solve",
           [](QpSolver& s, const QpProblem& qp) {
             QpResult r;
             s.solve(qp, r);
             return r;
           },
           "qp"_a,
           "Solves qp into a QpResult: a failed solve is reported by its status, ValueError for "
           "inconsistent sizes.");
  m.def("make_solver", &make_solver, "name"_a, "A QP backend by name: 'eiquadprog', 'daqp' or 'auto'.");
  m.def("available_solvers", &available_solvers,
        "Names of the QP backends built into this module: 'eiquadprog', and 'daqp' and 'auto' where "
        "DAQP was built.");
  m.def("default_solver", &default_solver, "The default QP backend: 'auto' (DAQP, eiquadprog as a fallback) where DAQP was built, else 'eiquadprog'.");

  nb::class_<Controller>(
      m, "Controller",
      "Whole-body inverse dynamics: step(q, v) returns the Solution (tau, qdd, f, status, timings).")
      .def(nb::init<const RobotModel&, const ControllerSettings&>(), "robot"_a,
           "settings"_a = ControllerSettings(),
           "A controller for robot (tasks and contacts must be built for its model), with settings.")
      .def_prop_ro("robot", &Controller::robot, "The robot model the controller was built for.")
      .def_prop_ro("settings", &Controller::settings, nb::rv_policy::copy,
                   "A copy of the settings (with the formulation and solver set since construction).")
      .def_prop_rw("formulation", [](const Controller& c) { return c.settings().formulation; },
                   &Controller::set_formulation,
                   "FormulationType of the QP; may be changed between steps.")
      .def_prop_rw("solver", [](const Controller& c) { return c.settings().solver; }, &Controller::set_solver,
                   "Name of the QP backend (one of available_solvers()); may be changed between steps.")
      .def("add_task",
           [](Controller& c, std::shared_ptr<Task> task, std::optional<int> priority) {
             if (priority)
               c.add_task(std::move(task), *priority);
             else
               c.add_task(std::move(task));
           },
           "task"_a, "priority"_a = nb::none(),
           "Adds a task; priority (0 = highest), if given, sets task.priority first. ValueError for a "
           "duplicate name or a task built for another robot.")
      .def_prop_ro("hierarchical", &Controller::hierarchical,
                   "The next solve is hierarchical: several priorities among the tasks, or an inequality task.")
      .def("hierarchy_levels", &Controller::hierarchy_levels,
           "The levels of the last hierarchical solve in the QP's variables (see qp).")
      .def("remove_task", &Controller::remove_task, "name"_a,
           "Removes a task by name; ValueError for an unknown one.")
      .def("has_task", &Controller::has_task, "name"_a,
           "Whether a task of that name is in the controller (the built-in regularisation tasks too).")
      .def("task", &Controller::task, "name"_a, "The task of that name; ValueError for an unknown one.")
      .def_prop_ro("task_names", &Controller::task_names,
                   "Names of the tasks added, in order (without the built-in regularisation tasks).")
      .def("add_contact", &Controller::add_contact, "contact"_a,
           "Makes a contact active (its drift reference is taken at the next step unless set); "
           "ValueError for a duplicate name or a contact of another robot.")
      .def("remove_contact", &Controller::remove_contact, "name"_a,
           "Deactivates a contact by name (ValueError for an unknown one); a ContactForceTask on it "
           "stays, void until the contact is added back.")
      .def("has_contact", &Controller::has_contact, "name"_a, "Whether a contact of that name is active.")
      .def("contact", &Controller::contact, "name"_a,
           "The active contact of that name; ValueError for an unknown one.")
      .def_prop_ro("contact_names",
                   [](const Controller& c) {
                     std::vector<std::string> names;
                     for (int i = 0; i < c.contacts().size(); ++i) names.push_back(c.contacts()[i].name());
                     return names;
                   },
                   "Names of the active contacts, in the order of their force variables in f.")
      .def("add_constraint", &Controller::add_constraint, "constraint"_a,
           "Adds a hard Constraint (ValueError for a duplicate name).")
      .def("set_external_wrench", &Controller::set_external_wrench, "frame"_a, "wrench"_a,
           "A measured external wrench [force; moment] (6: N, N m; world axes at the frame's "
           "origin) on the frame joins the dynamics from the next update: M qdd + h = S^T tau + "
           "Jc^T f + J_frame^T w. Setting a frame's wrench again replaces it; ValueError for an "
           "unknown frame or a non-finite wrench.")
      .def("clear_external_wrenches", &Controller::clear_external_wrenches,
           "Removes every external wrench (from the next update).")
      .def("external_wrench", &Controller::external_wrench, "frame"_a,
           "The wrench set on the frame (6; zero if none).")
      .def_prop_ro("torque_limits", &Controller::torque_limits, nb::rv_policy::reference_internal,
                   "The built-in TorqueLimits constraint (enabled by settings.torque_limits).")
      .def_prop_ro("joint_limits", &Controller::joint_limits, nb::rv_policy::reference_internal,
                   "The built-in JointLimits constraint (its settings from settings.joint_limits).")
      .def_prop_ro("friction_margin", &Controller::friction_margin, nb::rv_policy::reference_internal,
                   "The built-in FrictionMarginTask (weight settings.friction_margin; 0: off).")
      .def_prop_ro("force_regularization", &Controller::force_regularization,
                   nb::rv_policy::reference_internal,
                   "The built-in ForceRegularization task (weight settings.force_regularization).")
      // Solutions are returned as copies: one kept from an earlier tick must not change.
      .def("step", &Controller::step, "q"_a, "v"_a, nb::rv_policy::copy,
           "Updates the dynamics at (q, v), builds and solves the QP. Raises ValueError on bad input.")
      .def("update", &Controller::update, "q"_a, "v"_a,
           "Validates (q, v) (ValueError on bad input) and computes the dynamics there; step is "
           "update then solve.")
      .def("solve", &Controller::solve, nb::rv_policy::copy,
           "Builds and solves the QP at the state of the last update(q, v); returns the Solution.")
      .def_prop_ro("solution", &Controller::solution, nb::rv_policy::copy,
                   "The Solution of the last step or solve (a copy).")
      .def_prop_ro("state", &Controller::state, nb::rv_policy::reference_internal,
                   "The controller's RobotState (read-only), at the last update(q, v).")
      .def_prop_ro("contacts", &Controller::contacts, nb::rv_policy::reference_internal,
                   "The active contacts (what a task's compute receives).")
      .def_prop_ro("qp", &Controller::qp, nb::rv_policy::reference_internal,
                   "The QP of the last solve (without the screened limits on the ticks where its "
                   "solution satisfied them; hard constraints only, H and g zero, after a hierarchical "
                   "solve).")
      .def("contact_force", &Controller::contact_force, "name"_a,
           "Net force (3) or wrench (6, world axes) of a contact in the last solution.")
      .def("contact_forces",
           [](const Controller& c) {
             std::map<std::string, VectorXd> out;
             for (int i = 0; i < c.contacts().size(); ++i)
               out[c.contacts()[i].name()] = c.contact_force(c.contacts()[i].name());
             return out;
           },
           "Net force (3) or wrench (6, world axes) of every active contact in the last solution, by "
           "name.")
      .def("active_constraints", &Controller::active_constraints,
           "Inequality rows active in the last solution (ActiveConstraint list), named by their blocks.");
}

}  // namespace wbid::python
