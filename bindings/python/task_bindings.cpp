#include "bindings.hpp"
#include "python_extensions.hpp"

namespace wbid::python {

namespace {
/// A gain is a float (all axes) or an array (per axis).
void set_gain(TrackingTask& task, nb::handle value, bool kp) {
  if (nb::isinstance<nb::float_>(value) || nb::isinstance<nb::int_>(value)) {
    const double g = nb::cast<double>(value);
    kp ? task.set_kp(g) : task.set_kd(g);
  } else {
    VectorXd g;
    if (!nb::try_cast<VectorXd>(value, g))
      throw nb::type_error(("wbid: task '" + task.name() + "': " + (kp ? "kp" : "kd") +
                            " must be a float or a 1-D array of " + std::to_string(task.dim()) + " floats")
                               .c_str());
    kp ? task.set_kp(g) : task.set_kd(g);
  }
}

/// nb::cast with a TypeError naming the argument instead of std::bad_cast.
template <typename T>
T cast_or_raise(nb::handle value, const char* what, const char* expected) {
  T out;
  if (!nb::try_cast<T>(value, out))
    throw nb::type_error((std::string("wbid: ") + what + " must be " + expected).c_str());
  return out;
}

template <typename T>
void init_gains(T& task, nb::handle kp, nb::handle kd) {
  if (!kp.is_none()) set_gain(task, kp, true);
  if (!kd.is_none()) set_gain(task, kd, false);
}
}  // namespace

void bind_tasks(nb::module_& m) {
  nb::class_<Task, PyTask>(
      m, "Task",
      "A weighted cost weight x ||A y - b||^2 on (qdd, tau, f), at a priority level. Derive from it "
      "in Python to write a task: a constructor that calls Task's with (name, dim, weight, "
      "inequality), and a method "
      "compute(self, state, contacts, rows) that fills rows (wbid.LinearRows: rows.resize, then "
      "A_qdd / A_tau / A_f and lower / upper); wbid.PythonTask does that from an error and its "
      "Jacobian.")
      .def(nb::init<std::string, int, double, bool>(), "name"_a, "dim"_a, "weight"_a = 1.0,
           "inequality"_a = false,
           "For a Python subclass: dim rows, filled by its compute(state, contacts, rows); an "
           "inequality task's rows are bands (their violation is the cost).")
      .def("compute_rows",
           [](Task& t, const Controller& c) {
             t.check_robot(c.robot());
             return rows_at(t, c);
           },
           "controller"_a,
           "The task's rows at the controller's current state (controller.update(q, v) first) and "
           "active contacts (their kinematics computed at that state), as the formulation sees them.")
      .def_prop_ro("name", &Task::name, "The task's name (unique among a controller's tasks).")
      .def_prop_rw("weight", &Task::weight, &Task::set_weight,
                   "Weight (finite, >= 0) among the tasks of its priority level.")
      .def_prop_rw("priority", &Task::priority, &Task::set_priority,
                   "Strict priority level: 0 is the highest; tasks of one level combine by weight.")
      .def_prop_ro("is_inequality", &Task::is_inequality,
                   "Its rows are bands lower <= A y <= upper (their violation is the cost).")
      .def_prop_ro("dim", &Task::dim, "Number of rows.");

  nb::class_<BandTask, Task>(m, "BandTask",
                             "lower <= A qdd <= upper with a constant A (rows x nv); +-inf for an absent "
                             "bound. An inequality task: its violation is the cost.")
      .def(nb::init<const RobotModel&, std::string, const Eigen::Ref<const MatrixXd>&,
                    const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&, double>(),
           "robot"_a, "name"_a, "A"_a, "lower"_a, "upper"_a, "weight"_a = 1.0,
           "A (rows x nv) and the bounds (size rows each; lower <= upper, +-inf for none).")
      .def("set_bounds", &BandTask::set_bounds, "lower"_a, "upper"_a,
           "Sets the bounds (size dim each; no NaN, lower <= upper); ValueError otherwise.")
      .def("set_matrix", &BandTask::set_matrix, "A"_a, "Sets A (dim x nv, finite).")
      .def_prop_ro("matrix", &BandTask::matrix, nb::rv_policy::copy, "A (dim x nv).")
      .def_prop_ro("lower", &BandTask::lower, nb::rv_policy::copy, "Lower bounds on A qdd (dim; -inf: none).")
      .def_prop_ro("upper", &BandTask::upper, nb::rv_policy::copy, "Upper bounds on A qdd (dim; inf: none).");
  nb::class_<JointRangeTask, Task>(m, "JointRangeTask",
                                   "Joint positions kept in [q_min, q_max] at the horizon dt (q + dt qd + dt^2 "
                                   "qdd / 2): an inequality task that gives way below higher levels.")
      .def(nb::init<const RobotModel&, std::string, const std::vector<std::string>&,
                    const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&, double, double>(),
           "robot"_a, "name"_a, "joints"_a, "q_min"_a, "q_max"_a, "dt"_a = 0.1, "weight"_a = 1.0,
           "joints: actuated 1-DoF joint names (empty: all); q_min, q_max of their size (rad or m); "
           "dt: the horizon (s).")
      .def("set_range", &JointRangeTask::set_range, "q_min"_a, "q_max"_a,
           "Sets the range (size dim each, rad or m; lower <= upper).")
      .def_prop_ro("q_min", &JointRangeTask::q_min, nb::rv_policy::copy,
                   "Lower positions of the selected joints (dim, rad or m).")
      .def_prop_ro("q_max", &JointRangeTask::q_max, nb::rv_policy::copy,
                   "Upper positions of the selected joints (dim, rad or m).")
      .def_prop_ro("dt", &JointRangeTask::dt, "Horizon (s) at which the range holds.");
  nb::class_<CoMRegionTask, Task>(m, "CoMRegionTask",
                                  "The CoM's horizontal position kept in a convex region at the horizon dt: "
                                  "A (c + dt cd + dt^2 cdd / 2)_xy <= b (e.g. the support polygon shrunk by a "
                                  "margin); an inequality task that gives way below higher levels.")
      .def(nb::init<std::string, const Eigen::Ref<const MatrixXd>&, const Eigen::Ref<const VectorXd>&, double,
                    double>(),
           "name"_a, "A"_a, "b"_a, "dt"_a = 0.1, "weight"_a = 1.0,
           "A: k x 2 half-plane normals (world x, y), b: their k offsets (m); dt: the horizon (s).")
      .def("set_region", &CoMRegionTask::set_region, "A"_a, "b"_a,
           "Sets the half-planes (A: k x 2, b: k, finite); ValueError otherwise.")
      .def_prop_ro("matrix", &CoMRegionTask::matrix, nb::rv_policy::copy, "The half-planes' normals A (k x 2).")
      .def_prop_ro("bounds", &CoMRegionTask::bounds, nb::rv_policy::copy, "The half-planes' offsets b (k, m).")
      .def_prop_ro("dt", &CoMRegionTask::dt, "Horizon (s) at which the region holds.");
  nb::class_<CapturePointRegionTask, CoMRegionTask>(
      m, "CapturePointRegionTask",
      "The capture point xi = c + cd / omega kept in a convex region at the horizon dt: "
      "A (xi + dt xid)_xy <= b, xid = cd + cdd / omega (e.g. the support polygon: the robot can stop "
      "over its feet without a step); an inequality task.")
      .def(nb::init<std::string, const Eigen::Ref<const MatrixXd>&, const Eigen::Ref<const VectorXd>&, double,
                    double, double>(),
           "name"_a, "A"_a, "b"_a, "omega"_a, "dt"_a = 0.05, "weight"_a = 1.0,
           "A: k x 2 half-plane normals (world x, y), b: their k offsets (m); omega: sqrt(g / h) of "
           "the linear inverted pendulum (1/s, > 0); dt: the horizon (s).")
      .def_prop_rw("omega", &CapturePointRegionTask::omega, &CapturePointRegionTask::set_omega,
                   "sqrt(g / h) (1/s, > 0): the capture point is c + cd / omega.");

  nb::class_<TrackingTask, Task>(
      m, "TrackingTask",
      "A task tracking the PD reference xdd_ref = xdd_des + kp (x_des - x) + kd (xd_des - xd).")
      .def_prop_rw("kp", &TrackingTask::kp, [](TrackingTask& t, nb::handle g) { set_gain(t, g, true); },
                   nb::rv_policy::copy,
                   "Proportional gain: a float (all axes) or one per axis.")
      .def_prop_rw("kd", &TrackingTask::kd, [](TrackingTask& t, nb::handle g) { set_gain(t, g, false); },
                   nb::rv_policy::copy,
                   "Derivative gain: a float (all axes) or one per axis.")
      .def_prop_rw("mask", &TrackingTask::mask, &TrackingTask::set_mask, nb::rv_policy::copy, "1 keeps an axis, 0 drops it.");

  nb::class_<PostureTask, TrackingTask>(
      m, "PostureTask",
      "Joint-space task: qdd_j = qdd_des + kp (q_des - q_j) + kd (qd_des - qd_j) on actuated joints.")
      .def(
          "__init__",
          [](PostureTask* self, const RobotModel& robot, const std::string& name, double weight,
             const std::vector<std::string>& joints, nb::handle kp, nb::handle kd) {
            new (self) PostureTask(robot, name, weight, joints);
            init_gains(*self, kp, kd);
          },
          "robot"_a, "name"_a = "posture", "weight"_a = 1.0, "joints"_a = std::vector<std::string>{},
          "kp"_a = nb::none(), "kd"_a = nb::none(),
          "joints: actuated 1-DoF joint names (empty: all actuated joints); kp, kd: a float or one "
          "per joint (default 0). Without a reference it holds the joints where they are at its first "
          "compute.")
      .def("set_reference",
           nb::overload_cast<const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                             const Eigen::Ref<const VectorXd>&>(&PostureTask::set_reference),
           "q"_a, "v"_a, "a"_a,
           "Reference positions, velocities and accelerations of the selected joints (size dim each).")
      .def("set_reference", nb::overload_cast<const Eigen::Ref<const VectorXd>&>(&PostureTask::set_reference),
           "q"_a, "Reference positions of the selected joints (size dim); velocity and acceleration 0.")
      .def("set_reference_from_configuration", &PostureTask::set_reference_from_configuration, "q"_a,
           "Takes the reference from a full configuration q (size nq).")
      .def_prop_ro("q_des", &PostureTask::q_des, nb::rv_policy::copy,
                   "Reference positions of the selected joints (dim).");

  nb::enum_<FrameTaskType>(m, "FrameTaskType",
                           "Rows of a FrameTask: Pose (6, [linear; angular]), Position (3) or "
                           "Orientation (3).")
      .value("Pose", FrameTaskType::Pose)
      .value("Position", FrameTaskType::Position)
      .value("Orientation", FrameTaskType::Orientation);

  nb::class_<FrameTask, TrackingTask>(
      m, "FrameTask",
      "Task-space task on a frame: J qdd + Jdot qd = xdd_ref, rows [linear; angular] (Pose), linear "
      "(Position) or angular (Orientation), in World-aligned or Local axes. Position error p_des - p, "
      "orientation error log(R_des R^T).")
      .def(
          "__init__",
          [](FrameTask* self, const RobotModel& robot, const std::string& frame, const std::string& name,
             double weight, FrameTaskType type, Axes axes, nb::handle kp, nb::handle kd) {
            new (self) FrameTask(robot, frame, name, weight, type, axes);
            init_gains(*self, kp, kd);
          },
          "robot"_a, "frame"_a, "name"_a = "", "weight"_a = 1.0, "type"_a = FrameTaskType::Pose,
          "axes"_a = Axes::World, "kp"_a = nb::none(), "kd"_a = nb::none(),
          "frame: the frame's name (name defaults to it); kp, kd: a float or one per row (default "
          "0). Without a reference it holds the frame where it is at its first compute.")
      .def(
          "set_reference",
          [](FrameTask& t, const Vector3d& p, nb::handle R, nb::handle vel, nb::handle acc) {
            const Matrix3d rot = R.is_none() ? t.rotation_reference() : cast_or_raise<Matrix3d>(R, "rotation", "a 3x3 matrix");
            const Vector6d v = vel.is_none() ? Vector6d::Zero() : cast_or_raise<Vector6d>(vel, "velocity", "6 floats");
            const Vector6d a = acc.is_none() ? Vector6d::Zero() : cast_or_raise<Vector6d>(acc, "acceleration", "6 floats");
            t.set_reference(p, rot, v, a);
          },
          "position"_a, "rotation"_a = nb::none(), "velocity"_a = nb::none(),
          "acceleration"_a = nb::none(),
          "Desired world placement; velocity/acceleration are 6-vectors [linear; angular] in the "
          "task's axes (default 0); rotation defaults to the current reference.")
      .def_prop_ro("frame_id", &FrameTask::frame_id, "Index of the task's frame in the model.")
      .def_prop_ro("position_reference", &FrameTask::position_reference, nb::rv_policy::copy,
                   "Desired position of the frame's origin (world, m).")
      .def_prop_ro("rotation_reference", &FrameTask::rotation_reference, nb::rv_policy::copy,
                   "Desired rotation of the frame (3 x 3, frame to world).")
      .def_prop_ro("error", &FrameTask::error, nb::rv_policy::copy, "Last error [e_lin; e_ang] in the task's axes.");

  nb::class_<RelativeFrameTask, TrackingTask>(
      m, "RelativeFrameTask",
      "Frame a's placement relative to frame b (e.g. two hands holding one object), world axes: "
      "(J_a - J_b) qdd + (Jdot_a - Jdot_b) qd = xdd_ref; errors d_des - (p_a - p_b) and "
      "log(R_b R_des R_a^T) (R_des: a's rotation in b's frame); rows [linear; angular] (Pose), "
      "linear (Position) or angular (Orientation).")
      .def(
          "__init__",
          [](RelativeFrameTask* self, const RobotModel& robot, const std::string& frame_a,
             const std::string& frame_b, const std::string& name, double weight, FrameTaskType type,
             nb::handle kp, nb::handle kd) {
            new (self) RelativeFrameTask(robot, frame_a, frame_b, name, weight, type);
            init_gains(*self, kp, kd);
          },
          "robot"_a, "frame_a"_a, "frame_b"_a, "name"_a = "", "weight"_a = 1.0,
          "type"_a = FrameTaskType::Position, "kp"_a = nb::none(), "kd"_a = nb::none(),
          "name defaults to 'frame_a-frame_b'; kp, kd: a float or one per row (default 0). Without "
          "a reference it holds the frames' relative placement at its first compute.")
      .def(
          "set_reference",
          [](RelativeFrameTask& t, const Vector3d& d, nb::handle R, nb::handle vel, nb::handle acc) {
            const Matrix3d rot = R.is_none() ? t.rotation_reference() : cast_or_raise<Matrix3d>(R, "rotation", "a 3x3 matrix");
            const Vector6d v = vel.is_none() ? Vector6d::Zero() : cast_or_raise<Vector6d>(vel, "velocity", "6 floats");
            const Vector6d a = acc.is_none() ? Vector6d::Zero() : cast_or_raise<Vector6d>(acc, "acceleration", "6 floats");
            t.set_reference(d, rot, v, a);
          },
          "offset"_a, "rotation"_a = nb::none(), "velocity"_a = nb::none(), "acceleration"_a = nb::none(),
          "Desired p_a - p_b (world axes, m) and R_b^T R_a (default: the current reference); relative "
          "velocity / acceleration 6-vectors [linear; angular], world axes (default 0).")
      .def_prop_ro("frame_a", &RelativeFrameTask::frame_a, "Index of frame a in the model.")
      .def_prop_ro("frame_b", &RelativeFrameTask::frame_b, "Index of frame b in the model.")
      .def_prop_ro("offset_reference", &RelativeFrameTask::offset_reference, nb::rv_policy::copy,
                   "Desired p_a - p_b (world axes, m).")
      .def_prop_ro("rotation_reference", &RelativeFrameTask::rotation_reference, nb::rv_policy::copy,
                   "Desired R_b^T R_a (3 x 3).")
      .def_prop_ro("error", &RelativeFrameTask::error, nb::rv_policy::copy,
                   "Last error [e_lin; e_ang] (world axes).");

  nb::class_<CoMTaskBase, TrackingTask>(m, "CoMTaskBase",
                                       "Base of CoMTask and CoMForceTask: the CoM reference and "
                                       "error (world axes).")
      .def("set_reference", &CoMTaskBase::set_reference, "position"_a,
           "velocity"_a = Vector3d::Zero(), "acceleration"_a = Vector3d::Zero(),
           "Desired CoM position (m), velocity (m/s) and acceleration (m/s^2), world axes; without "
           "a reference the task holds the CoM where it is at its first compute.")
      .def_prop_ro("position_reference", &CoMTaskBase::position_reference, nb::rv_policy::copy,
                   "Desired CoM position (world, m).")
      .def_prop_ro("error", &CoMTaskBase::error, nb::rv_policy::copy, "Last c_des - c.");
  nb::class_<CoMTask, CoMTaskBase>(m, "CoMTask",
                                   "CoM at acceleration level: J_com qdd + Jdot_com qd = cdd_ref.")
      .def(
          "__init__",
          [](CoMTask* self, const std::string& name, double weight, nb::handle kp, nb::handle kd) {
            new (self) CoMTask(name, weight);
            init_gains(*self, kp, kd);
          },
          "name"_a = "com", "weight"_a = 1.0, "kp"_a = nb::none(), "kd"_a = nb::none(),
          "kp, kd: a float or one per axis (x, y, z; default 0).");
  nb::class_<CoMForceTask, CoMTaskBase>(
      m, "CoMForceTask", "CoM at force level: sum of contact forces = m (cdd_ref - g), on f only.")
      .def(
          "__init__",
          [](CoMForceTask* self, const std::string& name, double weight, nb::handle kp, nb::handle kd) {
            new (self) CoMForceTask(name, weight);
            init_gains(*self, kp, kd);
          },
          "name"_a = "com_force", "weight"_a = 1.0, "kp"_a = nb::none(), "kd"_a = nb::none(),
          "kp, kd: a float or one per axis (x, y, z; default 0).");

  nb::class_<MomentumTask, TrackingTask>(
      m, "MomentumTask",
      "Centroidal momentum: A_g qdd + Adot_g qd = hdot_des + Kd (h_des - h), rows [linear; angular] "
      "about the CoM, world axes (kp unused: momentum has no position). Angular rows only "
      "(mask [0, 0, 0, 1, 1, 1]) with h_des = 0: angular momentum damping.")
      .def(
          "__init__",
          [](MomentumTask* self, const std::string& name, double weight, nb::handle kd, nb::handle mask) {
            new (self) MomentumTask(name, weight);
            init_gains(*self, nb::none(), kd);
            if (!mask.is_none()) {  // any sequence of 6 numbers
              nb::object arr = nb::module_::import_("numpy").attr("asarray")(mask, "float64");
              self->set_mask(cast_or_raise<VectorXd>(arr, "mask", "6 floats"));
            }
          },
          "name"_a = "momentum", "weight"_a = 1.0, "kd"_a = nb::none(), "mask"_a = nb::none(),
          "kd: a float or one per row (default 0); mask: 6 values, 1 keeps a row of [linear; "
          "angular] (default: all).")
      .def("set_reference", &MomentumTask::set_reference, "momentum"_a, "rate"_a = Vector6d::Zero(),
           "Desired momentum h_des (kg m/s; kg m^2/s) and rate hdot_des (N; N m), 6 each, [linear; "
           "angular] about the CoM, world axes (default 0: damp it to rest).")
      .def_prop_ro("momentum_reference", &MomentumTask::momentum_reference, nb::rv_policy::copy,
                   "Desired momentum h_des (6, [linear; angular] about the CoM, world axes).")
      .def_prop_ro("error", &MomentumTask::error, nb::rv_policy::copy, "Last h_des - h.");

  nb::class_<ContactForceTask, Task>(
      m, "ContactForceTask",
      "||F_c - F_des||^2 on one contact's net force (3, point) or wrench (6, surface; world axes).")
      .def(nb::init<std::string, int, std::string, double>(), "contact"_a, "dim"_a = 3, "name"_a = "",
           "weight"_a = 1.0,
           "contact: the contact's name (active when the task is added); dim: 3 (a point contact's "
           "force) or 6 (a surface's wrench); name defaults to 'force:' and the contact's name.")
      .def("set_reference", &ContactForceTask::set_reference, "force"_a,
           "Desired net force (3, N) or wrench (6, [N; N m], world axes at the contact frame); "
           "default 0.");
  nb::class_<CoPTask, Task>(
      m, "CoPTask",
      "A sole's centre of pressure at a point of the sole: the moments of its contact's wrench about "
      "that point vanish, tau_x - p_y f_z = 0 and tau_y + p_x f_z = 0 (sole frame, N m): rows linear "
      "in its forces, zero for an unloaded sole.")
      .def(nb::init<std::string, std::string, double>(), "contact"_a, "name"_a = "", "weight"_a = 1.0,
           "contact: a surface contact's name; name defaults to 'cop:' and the contact's name; the "
           "reference is the sole's centre until set_reference.")
      .def("set_reference", &CoPTask::set_reference, "cop"_a,
           "Desired CoP (2, m) in the contact frame's x, y (the sole's plane).")
      .def_prop_ro("reference", &CoPTask::reference, nb::rv_policy::copy, "Desired CoP (2, m, sole frame).")
      .def_prop_ro("contact", &CoPTask::contact, "The contact's name.");
  nb::class_<TorqueTask, Task>(m, "TorqueTask", "||tau - tau_des||^2 (tau_des = 0 by default).")
      .def(nb::init<int, std::string, double>(), "na"_a, "name"_a = "torque", "weight"_a = 1e-4,
           "na: the robot's number of actuated joints (RobotModel.na).")
      .def("set_reference", &TorqueTask::set_reference, "tau"_a,
           "Desired torques tau_des (na, N m, in the order of tau).");

  nb::enum_<ForceWeighting>(m, "ForceWeighting",
                            "Kind of ForceRegularization: Identity (||f||^2), Matrix (sum over the "
                            "contact points of f_i^T W f_i, ForceRegularization.set_matrix) or "
                            "MinimizeTorques (||tau||^2), forces per robot weight.")
      .value("Identity", ForceWeighting::Identity)
      .value("Matrix", ForceWeighting::Matrix)
      .value("MinimizeTorques", ForceWeighting::MinimizeTorques);
  nb::class_<ForceRegularization, Task>(
      m, "ForceRegularization",
      "f^T W f with W = identity, a 3x3 matrix per contact point, or 'minimise torques' (||tau||^2).")
      .def_prop_rw("weighting", &ForceRegularization::weighting, &ForceRegularization::set_weighting,
                   "The ForceWeighting in use (default Identity).")
      .def("set_matrix", &ForceRegularization::set_matrix, "W"_a,
           "Sets a symmetric positive semi-definite W (3 x 3, world axes) and selects "
           "ForceWeighting.Matrix.");
  nb::class_<FrictionMarginTask, Task>(
      m, "FrictionMarginTask",
      "sum_i ||T_i f_i - s_i sum_j T_j f_j||^2 / s_i (forces per robot weight): tangential forces "
      "shared in proportion to the normal ones s_i of the last solution.")
      .def_prop_ro("shares", &FrictionMarginTask::shares,
                   "The shares s_i of the last compute: one per contact point in the order of f, "
                   "summing to 1.");
}

}  // namespace wbid::python
