#include "bindings.hpp"

namespace wbid::python {

void bind_robot(nb::module_& m) {
  nb::enum_<BaseType>(m, "BaseType").value("Fixed", BaseType::Fixed).value("FreeFlyer", BaseType::FreeFlyer);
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
      .def("load_srdf", &RobotModel::load_srdf, "path"_a, "package_dirs"_a = std::vector<std::string>{},
           "Reads the SRDF's reference configurations.")
      .def("reference_configuration", &RobotModel::reference_configuration, "name"_a)
      .def("reference_configuration_names", &RobotModel::reference_configuration_names)
      .def_prop_ro("nq", &RobotModel::nq)
      .def_prop_ro("nv", &RobotModel::nv)
      .def_prop_ro("na", &RobotModel::na, "Number of actuated joint velocities (size of tau).")
      .def_prop_ro("base_dofs", &RobotModel::base_dofs)
      .def_prop_ro("floating_base", &RobotModel::floating_base)
      .def_prop_ro("mass", &RobotModel::mass)
      .def_prop_ro("gravity", &RobotModel::gravity)
      .def("frame_id", &RobotModel::frame_id, "name"_a)
      .def("has_frame", &RobotModel::has_frame, "name"_a)
      .def("frame_names", &RobotModel::frame_names)
      .def_prop_ro("actuated_joint_names", &RobotModel::actuated_joint_names)
      .def("actuated_index", &RobotModel::actuated_index, "joint_name"_a)
      .def_prop_ro("effort_limit", &RobotModel::effort_limit, nb::rv_policy::copy)
      .def_prop_ro("velocity_limit", &RobotModel::velocity_limit, nb::rv_policy::copy)
      .def_prop_ro("lower_position_limit", &RobotModel::lower_position_limit, nb::rv_policy::copy)
      .def_prop_ro("upper_position_limit", &RobotModel::upper_position_limit, nb::rv_policy::copy)
      .def("neutral_configuration", &RobotModel::neutral_configuration);

  nb::class_<RobotState>(m, "RobotState", "Per-tick dynamics and kinematics (read-only view).")
      .def_prop_ro("q", &RobotState::q, nb::rv_policy::copy)
      .def_prop_ro("v", &RobotState::v, nb::rv_policy::copy)
      .def_prop_ro("M", &RobotState::M, nb::rv_policy::copy, "Joint-space inertia matrix.")
      .def_prop_ro("h", &RobotState::h, nb::rv_policy::copy, "Nonlinear effects C(q, v) v + g(q).")
      .def_prop_ro("com", &RobotState::com, nb::rv_policy::copy)
      .def_prop_ro("com_velocity", &RobotState::com_velocity, nb::rv_policy::copy)
      .def_prop_ro("com_drift", &RobotState::com_drift, nb::rv_policy::copy, "CoM acceleration at qdd = 0 (Jdot_com qd).")
      .def_prop_ro("com_jacobian", [](const RobotState& s) { return MatrixXd(s.com_jacobian()); })
      .def_prop_ro("centroidal_map", &RobotState::centroidal_map, nb::rv_policy::copy,
                   "A_g (6 x nv, [linear; angular] about the CoM, world axes).")
      .def_prop_ro("centroidal_momentum", &RobotState::centroidal_momentum, "h = A_g v.")
      .def_prop_ro("centroidal_drift", &RobotState::centroidal_drift, "Adot_g qd (momentum rate at qdd = 0).")
      .def("frame_position", &RobotState::frame_position, "frame"_a)
      .def("frame_rotation", &RobotState::frame_rotation, "frame"_a)
      .def("frame_jacobian",
           [](const RobotState& s, int frame, Axes axes) {
             MatrixXd J(6, s.robot().nv());
             s.frame_jacobian(frame, axes, J);
             return J;
           },
           "frame"_a, "axes"_a = Axes::World)
      .def("frame_velocity", &RobotState::frame_velocity, "frame"_a, "axes"_a = Axes::World)
      .def("frame_drift", &RobotState::frame_drift, "frame"_a, "axes"_a = Axes::World);
}

}  // namespace wbid::python
