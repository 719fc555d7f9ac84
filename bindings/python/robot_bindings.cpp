#include "bindings.hpp"

namespace wbid::python {

void bind_robot(nb::module_& m) {
  nb::enum_<BaseType>(m, "BaseType",
                      "Root joint of a model: Fixed (the root link attached to the world; q = joints) or "
                      "FreeFlyer (a floating base: q starts with [p, quat (x, y, z, w)], v with "
                      "[v, omega] in the base's LOCAL axes).")
      .value("Fixed", BaseType::Fixed)
      .value("FreeFlyer", BaseType::FreeFlyer);
  nb::enum_<Axes>(m, "Axes", "Axes of a 6D quantity: World-aligned at the frame origin, or the frame's Local axes.")
      .value("World", Axes::World)
      .value("Local", Axes::Local);

  nb::class_<RobotModel>(m, "RobotModel",
                         "Constant robot description (a Pinocchio model). Conventions are Pinocchio's: "
                         "q = [p_base, quat (x, y, z, w), joints], v = [v_base (LOCAL), omega (LOCAL), "
                         "joints]; tau has na entries in the order of v[6:] (free-flyer) or v.")
      .def_static("from_urdf", &RobotModel::from_urdf, "path"_a, "base"_a = BaseType::FreeFlyer,
                  "package_dirs"_a = std::vector<std::string>{},
                  "Parses a URDF file (package:// paths resolved against package_dirs).")
      .def_static("from_urdf_string", &RobotModel::from_urdf_string, "xml"_a,
                  "base"_a = BaseType::FreeFlyer, "Parses URDF text.")
      .def_static("from_mjcf", &RobotModel::from_mjcf, "path"_a,
                  "Parses a MuJoCo MJCF file: the file says the base (a freejoint on the root body: a "
                  "free flyer, none: fixed), bodies become frames, joint armature is kept; the "
                  "simulator can load the same file. ValueError for a missing or unreadable file.")
      .def("load_srdf", &RobotModel::load_srdf, "path"_a, "package_dirs"_a = std::vector<std::string>{},
           "Reads the SRDF's reference configurations.")
      .def("reference_configuration", &RobotModel::reference_configuration, "name"_a,
           "A configuration q (size nq) of the SRDF by name, e.g. 'standing'; ValueError for an "
           "unknown name (load_srdf first).")
      .def("reference_configuration_names", &RobotModel::reference_configuration_names,
           "Names of the reference configurations loaded from SRDFs (empty without one).")
      .def_prop_ro("nq", &RobotModel::nq,
                   "Size of a configuration q (Pinocchio's nq; a free-flyer adds 7: position and quaternion).")
      .def_prop_ro("nv", &RobotModel::nv,
                   "Size of a velocity v and of qdd (Pinocchio's nv; a free-flyer adds 6).")
      .def_prop_ro("na", &RobotModel::na, "Number of actuated joint velocities (size of tau).")
      .def_prop_ro("base_dofs", &RobotModel::base_dofs,
                   "Offset of the actuated velocities in v: 6 for a free-flyer, 0 for a fixed base.")
      .def_prop_ro("floating_base", &RobotModel::floating_base, "True for a free-flyer base (nv != na).")
      .def_prop_ro("mass", &RobotModel::mass,
                   "Mass of the moving bodies (kg); a fixed base's root link, attached to the world, is "
                   "not counted.")
      .def_prop_ro("gravity", &RobotModel::gravity,
                   "Gravity acceleration of the model (3, world axes, m/s^2), e.g. (0, 0, -9.81).")
      .def("frame_id", &RobotModel::frame_id, "name"_a,
           "Index of a frame (link, joint or fixed frame of the URDF) by name; ValueError naming the "
           "close matches for an unknown one.")
      .def("has_frame", &RobotModel::has_frame, "name"_a, "Whether the model has a frame of that name.")
      .def("frame_names", &RobotModel::frame_names, "Names of all frames, in the order of their indices (frame_id).")
      .def_prop_ro("actuated_joint_names", &RobotModel::actuated_joint_names,
                   "Names of the actuated joint velocities, in the order of tau (those of a multi-DoF "
                   "joint are its name with a suffix: name_0, name_1, ...).")
      .def("actuated_index", &RobotModel::actuated_index, "joint_name"_a,
           "Index in tau (0 to na - 1) of a 1-DoF actuated joint; ValueError for an unknown name.")
      .def_prop_ro("effort_limit", &RobotModel::effort_limit, nb::rv_policy::copy,
                   "URDF effort limits of the actuated joints (na, N m or N; inf where the URDF has none).")
      .def_prop_ro("velocity_limit", &RobotModel::velocity_limit, nb::rv_policy::copy,
                   "URDF velocity limits of the actuated joints (na, rad/s or m/s; inf where the URDF has "
                   "none).")
      .def_prop_ro("lower_position_limit", &RobotModel::lower_position_limit, nb::rv_policy::copy,
                   "URDF lower position limits of the actuated joints (na, rad or m; -inf where the URDF "
                   "has none or the joint is continuous).")
      .def_prop_ro("upper_position_limit", &RobotModel::upper_position_limit, nb::rv_policy::copy,
                   "URDF upper position limits of the actuated joints (na, rad or m; inf where the URDF "
                   "has none or the joint is continuous).")
      .def("neutral_configuration", &RobotModel::neutral_configuration,
           "Pinocchio's neutral configuration (size nq): the base at the origin with the identity "
           "quaternion (0, 0, 0, 1), the joints at zero.")
      .def("integrate", &RobotModel::integrate, "q"_a, "v"_a,
           "q (+) v: the configuration reached from q along v in unit time (Pinocchio's integrate).");

  nb::class_<RobotState>(m, "RobotState",
                         "Per-tick dynamics and kinematics: a controller's (controller.state, read-only) "
                         "or a standalone one, RobotState(robot) and update(q, v).")
      .def(nb::init<const RobotModel&>(), "robot"_a, nb::keep_alive<1, 2>(),
           "A standalone state of robot (it keeps the robot alive); call update(q, v) before reading it.")
      .def("update", &RobotState::update, "q"_a, "v"_a,
           "Dynamics and kinematics at (q, v) (Controller.update does it for the controller's state).")
      .def_prop_ro("robot", &RobotState::robot, nb::rv_policy::reference_internal,
                   "The RobotModel this state is computed for.")
      .def_prop_ro("q", &RobotState::q, nb::rv_policy::copy, "Configuration of the last update (nq).")
      .def_prop_ro("v", &RobotState::v, nb::rv_policy::copy,
                   "Velocity of the last update (nv; the base's part in its LOCAL axes).")
      .def_prop_ro("M", &RobotState::M, nb::rv_policy::copy, "Joint-space inertia matrix M(q) (nv x nv, symmetric).")
      .def_prop_ro("h", &RobotState::h, nb::rv_policy::copy, "Nonlinear effects C(q, v) v + g(q) (nv): M qdd + h = S^T tau + J^T f.")
      .def_prop_ro("com", &RobotState::com, nb::rv_policy::copy, "Centre of mass position c (world, m).")
      .def_prop_ro("com_velocity", &RobotState::com_velocity, nb::rv_policy::copy,
                   "Centre of mass velocity J_com v (world axes, m/s).")
      .def_prop_ro("com_drift", &RobotState::com_drift, nb::rv_policy::copy, "CoM acceleration at qdd = 0 (Jdot_com qd).")
      .def_prop_ro("com_jacobian", [](const RobotState& s) { return MatrixXd(s.com_jacobian()); },
                   "J_com (3 x nv, world axes): the CoM velocity is J_com v.")
      .def_prop_ro("centroidal_map", &RobotState::centroidal_map, nb::rv_policy::copy,
                   "A_g (6 x nv, [linear; angular] about the CoM, world axes).")
      .def_prop_ro("centroidal_momentum", &RobotState::centroidal_momentum, "h = A_g v.")
      .def_prop_ro("centroidal_drift", &RobotState::centroidal_drift, "Adot_g qd (momentum rate at qdd = 0).")
      .def("frame_position", &RobotState::frame_position, "frame"_a,
           "World position (m) of a frame's origin; frame is an index (RobotModel.frame_id).")
      .def("frame_rotation", &RobotState::frame_rotation, "frame"_a,
           "Rotation matrix (3 x 3, frame to world) of a frame, by index.")
      .def("frame_jacobian",
           [](const RobotState& s, int frame, Axes axes) {
             MatrixXd J(6, s.robot().nv());
             s.frame_jacobian(frame, axes, J);
             return J;
           },
           "frame"_a, "axes"_a = Axes::World,
           "Jacobian (6 x nv, rows [linear; angular]) of a frame's origin, in World-aligned (default) "
           "or the frame's Local axes: its velocity is J v.")
      .def("frame_velocity", &RobotState::frame_velocity, "frame"_a, "axes"_a = Axes::World,
           "Spatial velocity [linear (m/s); angular (rad/s)] of a frame's origin in the given axes.")
      .def("frame_drift", &RobotState::frame_drift, "frame"_a, "axes"_a = Axes::World,
           "Jdot v of a frame's origin: its classical acceleration [linear; angular] at qdd = 0, in "
           "the given axes.");
}

}  // namespace wbid::python
