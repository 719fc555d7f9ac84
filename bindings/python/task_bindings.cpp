#include "bindings.hpp"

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
  nb::class_<Task>(m, "Task", "A weighted cost weight * ||A y - b||^2 on (qdd, tau, f), at a priority level.")
      .def_prop_ro("name", &Task::name)
      .def_prop_rw("weight", &Task::weight, &Task::set_weight)
      .def_prop_rw("priority", &Task::priority, &Task::set_priority,
                   "Strict priority level: 0 is the highest; tasks of one level combine by weight.")
      .def_prop_ro("is_inequality", &Task::is_inequality,
                   "Its rows are bands lower <= A y <= upper (their violation is the cost).")
      .def_prop_ro("dim", &Task::dim);

  nb::class_<BandTask, Task>(m, "BandTask",
                             "lower <= A qdd <= upper with a constant A (rows x nv); +-inf for an absent "
                             "bound. An inequality task: its violation is the cost.")
      .def(nb::init<const RobotModel&, std::string, const Eigen::Ref<const MatrixXd>&,
                    const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&, double>(),
           "robot"_a, "name"_a, "A"_a, "lower"_a, "upper"_a, "weight"_a = 1.0)
      .def("set_bounds", &BandTask::set_bounds, "lower"_a, "upper"_a)
      .def("set_matrix", &BandTask::set_matrix, "A"_a)
      .def_prop_ro("matrix", &BandTask::matrix, nb::rv_policy::copy)
      .def_prop_ro("lower", &BandTask::lower, nb::rv_policy::copy)
      .def_prop_ro("upper", &BandTask::upper, nb::rv_policy::copy);
  nb::class_<JointRangeTask, Task>(m, "JointRangeTask",
                                   "Joint positions kept in [q_min, q_max] at the horizon dt (q + dt qd + dt^2 "
                                   "qdd / 2): an inequality task that gives way below higher levels.")
      .def(nb::init<const RobotModel&, std::string, const std::vector<std::string>&,
                    const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&, double, double>(),
           "robot"_a, "name"_a, "joints"_a, "q_min"_a, "q_max"_a, "dt"_a = 0.1, "weight"_a = 1.0)
      .def("set_range", &JointRangeTask::set_range, "q_min"_a, "q_max"_a)
      .def_prop_ro("q_min", &JointRangeTask::q_min, nb::rv_policy::copy)
      .def_prop_ro("q_max", &JointRangeTask::q_max, nb::rv_policy::copy)
      .def_prop_ro("dt", &JointRangeTask::dt);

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
          "kp"_a = nb::none(), "kd"_a = nb::none())
      .def("set_reference",
           nb::overload_cast<const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                             const Eigen::Ref<const VectorXd>&>(&PostureTask::set_reference),
           "q"_a, "v"_a, "a"_a)
      .def("set_reference", nb::overload_cast<const Eigen::Ref<const VectorXd>&>(&PostureTask::set_reference),
           "q"_a, "Reference positions of the selected joints.")
      .def("set_reference_from_configuration", &PostureTask::set_reference_from_configuration, "q"_a,
           "Takes the reference from a full configuration q (size nq).")
      .def_prop_ro("q_des", &PostureTask::q_des, nb::rv_policy::copy);

  nb::enum_<FrameTaskType>(m, "FrameTaskType")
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
          "axes"_a = Axes::World, "kp"_a = nb::none(), "kd"_a = nb::none())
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
      .def_prop_ro("frame_id", &FrameTask::frame_id)
      .def_prop_ro("position_reference", &FrameTask::position_reference, nb::rv_policy::copy)
      .def_prop_ro("rotation_reference", &FrameTask::rotation_reference, nb::rv_policy::copy)
      .def_prop_ro("error", &FrameTask::error, nb::rv_policy::copy, "Last error [e_lin; e_ang] in the task's axes.");

  nb::class_<CoMTaskBase, TrackingTask>(m, "CoMTaskBase")
      .def("set_reference", &CoMTaskBase::set_reference, "position"_a,
           "velocity"_a = Vector3d::Zero(), "acceleration"_a = Vector3d::Zero())
      .def_prop_ro("position_reference", &CoMTaskBase::position_reference, nb::rv_policy::copy)
      .def_prop_ro("error", &CoMTaskBase::error, nb::rv_policy::copy, "Last c_des - c.");
  nb::class_<CoMTask, CoMTaskBase>(m, "CoMTask",
                                   "CoM at acceleration level: J_com qdd + Jdot_com qd = cdd_ref.")
      .def(
          "__init__",
          [](CoMTask* self, const std::string& name, double weight, nb::handle kp, nb::handle kd) {
            new (self) CoMTask(name, weight);
            init_gains(*self, kp, kd);
          },
          "name"_a = "com", "weight"_a = 1.0, "kp"_a = nb::none(), "kd"_a = nb::none());
  nb::class_<CoMForceTask, CoMTaskBase>(
      m, "CoMForceTask", "CoM at force level: sum of contact forces = m (cdd_ref - g), on f only.")
      .def(
          "__init__",
          [](CoMForceTask* self, const std::string& name, double weight, nb::handle kp, nb::handle kd) {
            new (self) CoMForceTask(name, weight);
            init_gains(*self, kp, kd);
          },
          "name"_a = "com_force", "weight"_a = 1.0, "kp"_a = nb::none(), "kd"_a = nb::none());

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
          "name"_a = "momentum", "weight"_a = 1.0, "kd"_a = nb::none(), "mask"_a = nb::none())
      .def("set_reference", &MomentumTask::set_reference, "momentum"_a, "rate"_a = Vector6d::Zero())
      .def_prop_ro("momentum_reference", &MomentumTask::momentum_reference, nb::rv_policy::copy)
      .def_prop_ro("error", &MomentumTask::error, nb::rv_policy::copy, "Last h_des - h.");

  nb::class_<ContactForceTask, Task>(
      m, "ContactForceTask",
      "||F_c - F_des||^2 on one contact's net force (3, point) or wrench (6, surface; world axes).")
      .def(nb::init<std::string, int, std::string, double>(), "contact"_a, "dim"_a = 3, "name"_a = "",
           "weight"_a = 1.0)
      .def("set_reference", &ContactForceTask::set_reference, "force"_a);
  nb::class_<TorqueTask, Task>(m, "TorqueTask", "||tau - tau_des||^2 (tau_des = 0 by default).")
      .def(nb::init<int, std::string, double>(), "na"_a, "name"_a = "torque", "weight"_a = 1e-4)
      .def("set_reference", &TorqueTask::set_reference, "tau"_a);

  nb::enum_<ForceWeighting>(m, "ForceWeighting")
      .value("Identity", ForceWeighting::Identity)
      .value("Matrix", ForceWeighting::Matrix)
      .value("MinimizeTorques", ForceWeighting::MinimizeTorques);
  nb::class_<ForceRegularization, Task>(
      m, "ForceRegularization",
      "f^T W f with W = identity, a 3x3 matrix per contact point, or 'minimise torques' (||tau||^2).")
      .def_prop_rw("weighting", &ForceRegularization::weighting, &ForceRegularization::set_weighting)
      .def("set_matrix", &ForceRegularization::set_matrix, "W"_a);
  nb::class_<FrictionMarginTask, Task>(
      m, "FrictionMarginTask",
      "sum_i ||T_i f_i - s_i sum_j T_j f_j||^2 / s_i (forces per robot weight): tangential forces "
      "shared in proportion to the normal ones s_i of the last solution.")
      .def_prop_ro("shares", &FrictionMarginTask::shares);
}

}  // namespace wbid::python
