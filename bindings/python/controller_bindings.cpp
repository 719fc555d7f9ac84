#include "bindings.hpp"

namespace wbid::python {

void bind_controller(nb::module_& m) {
  nb::class_<Constraint>(m, "Constraint")
      .def_prop_ro("name", &Constraint::name)
      .def_prop_rw("enabled", &Constraint::enabled, &Constraint::set_enabled);
  nb::class_<TorqueLimits, Constraint>(m, "TorqueLimits", "tau_min <= tau <= tau_max (default: URDF effort).")
      .def("set_limits", &TorqueLimits::set_limits, "tau_min"_a, "tau_max"_a)
      .def_prop_ro("tau_min", &TorqueLimits::tau_min, nb::rv_policy::copy)
      .def_prop_ro("tau_max", &TorqueLimits::tau_max, nb::rv_policy::copy);
  nb::class_<JointLimitSettings>(m, "JointLimitSettings",
                                 "Which joint limits are on, and the horizon dt (s) of the velocity and "
                                 "position limits.")
      .def(nb::init<>())
      .def("__init__",
           [](JointLimitSettings* s, bool acceleration, bool velocity, bool position, double dt) {
             new (s) JointLimitSettings{acceleration, velocity, position, dt};
           },
           "acceleration"_a = false, "velocity"_a = false, "position"_a = false, "dt"_a = 0.01)
      .def_rw("acceleration", &JointLimitSettings::acceleration)
      .def_rw("velocity", &JointLimitSettings::velocity)
      .def_rw("position", &JointLimitSettings::position)
      .def_rw("dt", &JointLimitSettings::dt);
  nb::class_<JointLimits, Constraint>(
      m, "JointLimits",
      "Bounds on the actuated qdd from acceleration, velocity (qd + dt qdd) and position "
      "(q + dt qd + dt^2 qdd / 2) limits.")
      .def_prop_rw("settings", &JointLimits::settings, &JointLimits::set_settings,
                   nb::rv_policy::copy)
      .def("set_acceleration_limit", &JointLimits::set_acceleration_limit, "qdd_max"_a)
      .def("set_velocity_limit", &JointLimits::set_velocity_limit, "v_max"_a)
      .def("set_position_limits", &JointLimits::set_position_limits, "q_min"_a, "q_max"_a);

  nb::enum_<FormulationType>(m, "FormulationType",
                             "Full: y = (qdd, tau, f). Reduced: y = (qdd, f), tau recovered after.")
      .value("Full", FormulationType::Full)
      .value("Reduced", FormulationType::Reduced);
  nb::enum_<SolveStatus>(m, "SolveStatus")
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
      "mode, tau = -damping * qd within the torque limits.")
      .def(nb::init<>())
      .def_rw("enabled", &RelaxationSettings::enabled)
      .def_rw("constraint_weight", &RelaxationSettings::constraint_weight)
      .def_rw("contact_weight", &RelaxationSettings::contact_weight)
      .def_rw("damping", &RelaxationSettings::damping);

  nb::class_<ControllerSettings>(m, "ControllerSettings")
      .def(nb::init<>())
      .def_rw("formulation", &ControllerSettings::formulation)
      .def_rw("solver", &ControllerSettings::solver)
      .def_rw("acceleration_regularization", &ControllerSettings::acceleration_regularization)
      .def_rw("force_regularization", &ControllerSettings::force_regularization)
      .def_rw("force_weighting", &ControllerSettings::force_weighting)
      .def_rw("friction_margin", &ControllerSettings::friction_margin,
              "Weight of the friction-margin task (0: off): tangential forces shared in proportion "
              "to the normal ones.")
      .def_rw("relaxation", &ControllerSettings::relaxation)
      .def_rw("torque_limits", &ControllerSettings::torque_limits)
      .def_rw("joint_limits", &ControllerSettings::joint_limits)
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
      .def_ro("update", &Timings::update)
      .def_ro("build", &Timings::build)
      .def_ro("solve", &Timings::solve)
      .def_ro("total", &Timings::total)
      .def("__repr__", [](const Timings& t) {
        return "Timings(update=" + std::to_string(t.update) + ", build=" + std::to_string(t.build) +
               ", solve=" + std::to_string(t.solve) + ", total=" + std::to_string(t.total) + ")";
      });
  nb::class_<ActiveConstraint>(m, "ActiveConstraint")
      .def_ro("block", &ActiveConstraint::block)
      .def_ro("source", &ActiveConstraint::source)
      .def_ro("row", &ActiveConstraint::row)
      .def_ro("upper", &ActiveConstraint::upper)
      .def("__repr__", [](const ActiveConstraint& a) {
        return "ActiveConstraint(" + a.block + (a.source.empty() ? "" : "/" + a.source) + ", row " +
               std::to_string(a.row) + (a.upper ? ", upper)" : ", lower)");
      });

  // Arrays are returned as copies: a later step must not change what the caller kept.
  nb::class_<Solution>(m, "Solution",
                       "Result of one step. `ok`: the problem as stated was solved; `has_command`: "
                       "tau is a fresh command (solved, relaxed or damping mode).")
      .def_prop_ro("status", [](const Solution& s) { return s.status; })
      .def_prop_ro("ok", &Solution::ok)
      .def_prop_ro("has_command", &Solution::has_command)
      .def_prop_ro("message", [](const Solution& s) { return s.message; })
      .def_prop_ro("tau", [](const Solution& s) { return VectorXd(s.tau); }, "Actuated torques (na).")
      .def_prop_ro("qdd", [](const Solution& s) { return VectorXd(s.qdd); }, "Accelerations (nv).")
      .def_prop_ro("f", [](const Solution& s) { return VectorXd(s.f); },
                   "Stacked force variables of the active contacts (world axes).")
      .def_prop_ro("iterations", [](const Solution& s) { return s.iterations; })
      .def_prop_ro("objective", [](const Solution& s) { return s.objective; })
      .def_prop_ro("timings", [](const Solution& s) { return s.timings; })
      .def_prop_ro("levels", [](const Solution& s) { return s.levels; },
                   "Per priority level of a hierarchical solve, highest first (empty: weighted).");

  nb::class_<LevelReport>(m, "LevelReport",
                          "What a priority level achieved: residual = ||E x - e|| of its weighted "
                          "equality rows, violation = sqrt(sum w s^2) of its inequality rows, the "
                          "inequality rows active in its QP, iterations, time (us), solved.")
      .def_ro("priority", &LevelReport::priority)
      .def_ro("residual", &LevelReport::residual)
      .def_ro("violation", &LevelReport::violation)
      .def_ro("active_rows", &LevelReport::active_rows)
      .def_ro("iterations", &LevelReport::iterations)
      .def_ro("time", &LevelReport::time)
      .def_ro("solved", &LevelReport::solved)
      .def("__repr__", [](const LevelReport& r) {
        return "LevelReport(priority=" + std::to_string(r.priority) + ", residual=" + std::to_string(r.residual) +
               ", violation=" + std::to_string(r.violation) + ", active_rows=" + std::to_string(r.active_rows) +
               ", time=" + std::to_string(r.time) + (r.solved ? ")" : ", not solved)");
      });
  nb::class_<HierarchyLevel>(m, "HierarchyLevel",
                             "One level's rows in the QP's variables x: cost ||E x - e||^2 + sum_i "
                             "slack_weight_i s_i^2, s the violation of lower <= D x <= upper.")
      .def(nb::init<>())
      .def_rw("priority", &HierarchyLevel::priority)
      .def_rw("E", &HierarchyLevel::E)
      .def_rw("e", &HierarchyLevel::e)
      .def_rw("D", &HierarchyLevel::D)
      .def_rw("lower", &HierarchyLevel::lower)
      .def_rw("upper", &HierarchyLevel::upper)
      .def_rw("slack_weight", &HierarchyLevel::slack_weight);
  nb::class_<HierarchySolver>(m, "HierarchySolver",
                              "Strict priorities as a cascade of QPs over the hard constraints of a "
                              "QpProblem (its H and g ignored).")
      .def(nb::init<std::string>(), "solver"_a = default_solver())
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
      .def(nb::init<>())
      .def_rw("H", &QpProblem::H)
      .def_rw("g", &QpProblem::g)
      .def_rw("A", &QpProblem::A)
      .def_rw("b", &QpProblem::b)
      .def_rw("C", &QpProblem::C)
      .def_rw("l", &QpProblem::l)
      .def_rw("u", &QpProblem::u);
  nb::enum_<QpStatus>(m, "QpStatus")
      .value("Solved", QpStatus::Solved)
      .value("Infeasible", QpStatus::Infeasible)
      .value("MaxIterations", QpStatus::MaxIterations)
      .value("NumericalError", QpStatus::NumericalError);
  nb::class_<QpResult>(m, "QpResult")
      .def(nb::init<>())
      .def_ro("status", &QpResult::status)
      .def_prop_ro("y", [](const QpResult& r) { return VectorXd(r.y); })
      .def_prop_ro("active", [](const QpResult& r) { return Eigen::VectorXi(r.active); })
      .def_ro("iterations", &QpResult::iterations)
      .def_ro("objective", &QpResult::objective);
  nb::class_<QpSolver>(m, "QpSolver")
      .def_prop_ro("name", &QpSolver::name)
      .def("solve",
           [](QpSolver& s, const QpProblem& qp) {
             QpResult r;
             s.solve(qp, r);
             return r;
           },
           "qp"_a);
  m.def("make_solver", &make_solver, "name"_a, "A QP backend by name: 'eiquadprog', 'daqp' or 'auto'.");
  m.def("available_solvers", &available_solvers);
  m.def("default_solver", &default_solver, "The default QP backend: 'auto' (DAQP, eiquadprog as a fallback) where DAQP was built, else 'eiquadprog'.");

  nb::class_<Controller>(
      m, "Controller",
      "Whole-body inverse dynamics: step(q, v) returns the Solution (tau, qdd, f, status, timings).")
      .def(nb::init<const RobotModel&, const ControllerSettings&>(), "robot"_a,
           "settings"_a = ControllerSettings())
      .def_prop_ro("robot", &Controller::robot)
      .def_prop_ro("settings", &Controller::settings, nb::rv_policy::copy)
      .def_prop_rw("formulation", [](const Controller& c) { return c.settings().formulation; },
                   &Controller::set_formulation)
      .def_prop_rw("solver", [](const Controller& c) { return c.settings().solver; }, &Controller::set_solver)
      .def("add_task",
           [](Controller& c, std::shared_ptr<Task> task, std::optional<int> priority) {
             if (priority)
               c.add_task(std::move(task), *priority);
             else
               c.add_task(std::move(task));
           },
           "task"_a, "priority"_a = nb::none(),
           "Adds a task; `priority` (0 = highest) sets task.priority first.")
      .def_prop_ro("hierarchical", &Controller::hierarchical,
                   "The next solve is hierarchical: several priorities among the tasks, or an inequality task.")
      .def("hierarchy_levels", &Controller::hierarchy_levels,
           "The levels of the last hierarchical solve in the QP's variables (see qp).")
      .def("remove_task", &Controller::remove_task, "name"_a)
      .def("has_task", &Controller::has_task, "name"_a)
      .def("task", &Controller::task, "name"_a)
      .def_prop_ro("task_names", &Controller::task_names)
      .def("add_contact", &Controller::add_contact, "contact"_a)
      .def("remove_contact", &Controller::remove_contact, "name"_a)
      .def("has_contact", &Controller::has_contact, "name"_a)
      .def("contact", &Controller::contact, "name"_a)
      .def_prop_ro("contact_names",
                   [](const Controller& c) {
                     std::vector<std::string> names;
                     for (int i = 0; i < c.contacts().size(); ++i) names.push_back(c.contacts()[i].name());
                     return names;
                   })
      .def("add_constraint", &Controller::add_constraint, "constraint"_a)
      .def_prop_ro("torque_limits", &Controller::torque_limits, nb::rv_policy::reference_internal)
      .def_prop_ro("joint_limits", &Controller::joint_limits, nb::rv_policy::reference_internal)
      .def_prop_ro("friction_margin", &Controller::friction_margin, nb::rv_policy::reference_internal)
      .def_prop_ro("force_regularization", &Controller::force_regularization,
                   nb::rv_policy::reference_internal)
      // Solutions are returned as copies: one kept from an earlier tick must not change.
      .def("step", &Controller::step, "q"_a, "v"_a, nb::rv_policy::copy,
           "Updates the dynamics at (q, v), builds and solves the QP. Raises ValueError on bad input.")
      .def("update", &Controller::update, "q"_a, "v"_a)
      .def("solve", &Controller::solve, nb::rv_policy::copy)
      .def_prop_ro("solution", &Controller::solution, nb::rv_policy::copy)
      .def_prop_ro("state", &Controller::state, nb::rv_policy::reference_internal)
      .def_prop_ro("qp", &Controller::qp, nb::rv_policy::reference_internal)
      .def("contact_force", &Controller::contact_force, "name"_a,
           "Net force (3) or wrench (6, world axes) of a contact in the last solution.")
      .def("contact_forces",
           [](const Controller& c) {
             std::map<std::string, VectorXd> out;
             for (int i = 0; i < c.contacts().size(); ++i)
               out[c.contacts()[i].name()] = c.contact_force(c.contacts()[i].name());
             return out;
           })
      .def("active_constraints", &Controller::active_constraints);
}

}  // namespace wbid::python
