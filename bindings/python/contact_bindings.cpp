#include "bindings.hpp"

namespace wbid::python {

void bind_contacts(nb::module_& m) {
  nb::enum_<ConeApproximation>(m, "ConeApproximation",
                               "Inner pyramid (conservative, edges on the cone) or Outer (facets tangent).")
      .value("Inner", ConeApproximation::Inner)
      .value("Outer", ConeApproximation::Outer);
  nb::class_<FrictionCone>(m, "FrictionCone", "Linearised friction cone: a pyramid of >= 4 facets.")
      .def(nb::init<>(), "The default cone: mu = 0.7, 4 facets, Inner.")
      .def("__init__",
           [](FrictionCone* c, double mu, int facets, ConeApproximation approximation) {
             new (c) FrictionCone{mu, facets, approximation};
             c->validate();
           },
           "mu"_a, "facets"_a = 4, "approximation"_a = ConeApproximation::Inner,
           "A cone of friction coefficient mu (0 < mu <= 1000) with 4 to 64 facets; ValueError "
           "otherwise.")
      .def_rw("mu", &FrictionCone::mu,
              "Friction coefficient: the tangential force is at most mu times the normal one.")
      .def_rw("facets", &FrictionCone::facets, "Number of facets of the pyramid (4 to 64): rows per contact point.")
      .def_rw("approximation", &FrictionCone::approximation,
              "ConeApproximation: Inner (conservative, mu cos(pi / facets) on the facets) or Outer (mu).");

  nb::class_<Contact>(m, "Contact",
                      "Rigid contact: J qdd + Jdot qd = -kp e - kd edot, forces in world axes.")
      .def_prop_ro("name", &Contact::name, "The contact's name (default: its frame's name).")
      .def_prop_ro("frame_id", &Contact::frame_id, "Index of the contact frame in the model.")
      .def_prop_ro("motion_dim", &Contact::motion_dim,
                   "Rows of the motion constraint: 3 (point) or 6 (surface); also the size of the net force.")
      .def_prop_ro("force_dim", &Contact::force_dim, "Number of force variables: 3 per contact point (world axes).")
      .def_prop_rw("friction_cone", &Contact::friction_cone, &Contact::set_friction_cone,
                   nb::rv_policy::copy,
                   "The FrictionCone of every contact point (a copy: assign a cone to change it).")
      .def_prop_rw("mu", [](const Contact& c) { return c.friction_cone().mu; },
                   &Contact::set_friction_coefficient,
                   "Friction coefficient of the cone (setting it keeps the facets and the approximation).")
      .def("set_normal_force_bounds", &Contact::set_normal_force_bounds, "min"_a, "max"_a,
           "Bounds on the total normal force (N); ramp max to 0 to release the contact smoothly.")
      .def_prop_ro("min_normal_force", &Contact::min_normal_force,
                   "Lower bound on the total normal force (N; default 0).")
      .def_prop_ro("max_normal_force", &Contact::max_normal_force,
                   "Upper bound on the total normal force (N; default inf).")
      .def("set_drift_gains", &Contact::set_drift_gains, "kp"_a, "kd"_a,
           "PD gains (1/s^2, 1/s; finite, >= 0) of the drift correction towards the reference "
           "placement (default 0: none).")
      .def("set_reference", &Contact::set_reference, "position"_a, "rotation"_a = Matrix3d::Identity(),
           "World position (m) and rotation (frame to world; a surface's orientation) the drift "
           "correction holds; by default the placement at the contact's first compute.")
      .def_prop_ro("normal", &Contact::normal, nb::rv_policy::copy,
                   "Unit normal (world axes) of the friction cones at the last compute (a surface's: "
                   "its frame's z axis).")
      .def("compute", &Contact::compute, "state"_a,
           "The contact's kinematics at this state (the controller calls it each tick).")
      .def_prop_ro("motion_jacobian", &Contact::motion_jacobian, nb::rv_policy::copy,
                   "J of the motion rows J qdd + F f = rhs (motion_dim x nv), after compute().")
      .def_prop_ro("motion_rhs", &Contact::motion_rhs, nb::rv_policy::copy,
                   "rhs of the motion rows: -Jdot qd minus the drift correction.")
      .def_prop_ro("motion_force_matrix", &Contact::motion_force_matrix, nb::rv_policy::copy,
                   "F of the motion rows (empty for a rigid contact).")
      .def_prop_ro("force_jacobian", &Contact::force_jacobian, nb::rv_policy::copy,
                   "J_f (force_dim x nv): the generalized force of the contact is J_f^T f.")
      .def_prop_ro("net_force_map", &Contact::net_force_map, nb::rv_policy::copy,
                   "Maps the force variables to the net force (3) or wrench (6, world axes at the frame).");
  nb::class_<PointContact, Contact>(m, "PointContact", "Point contact: 3 force variables, 3 motion rows.")
      .def(nb::init<const RobotModel&, const std::string&, std::string, double, const Vector3d&>(),
           "robot"_a, "frame"_a, "name"_a = "", "mu"_a = 0.7, "normal"_a = Vector3d::UnitZ(),
           "A point contact at a frame's origin (frame: its name; name defaults to it), friction "
           "coefficient mu, ground normal in world axes.")
      .def("set_normal", &PointContact::set_normal, "normal"_a,
           "Sets the ground normal (world axes; normalised, ValueError for a zero vector).");
  nb::class_<SurfaceContact, Contact>(
      m, "SurfaceContact",
      "Flat surface contact (a sole): corner forces with friction cones, 6 motion rows; normal = frame z.")
      .def(nb::init<const RobotModel&, const std::string&, double, double, std::string, double>(),
           "robot"_a, "frame"_a, "length"_a, "width"_a, "name"_a = "", "mu"_a = 0.7,
           "A length x width rectangle (m, along the frame's x and y axes) centred at the frame "
           "origin: 4 corner points.")
      .def(nb::init<const RobotModel&, const std::string&, const std::vector<Vector3d>&, std::string, double>(),
           "robot"_a, "frame"_a, "points"_a, "name"_a = "", "mu"_a = 0.7,
           "A convex patch of >= 3 points (frame coordinates, in its z = 0 plane, not collinear).");
  nb::class_<CompliantContact, Contact>(
      m, "CompliantContact",
      "Point contact on soft ground: f_n = K eps + D eps_dot with the penetration eps propagated "
      "from the previous ticks (eps_k = 2 eps_{k-1} - eps_{k-2} - dt^2 n.(J qdd + Jdot qd)); "
      "tangential motion rigid; friction cone on f.")
      .def(nb::init<const RobotModel&, const std::string&, double, double, double, std::string, double,
                    const Vector3d&>(),
           "robot"_a, "frame"_a, "stiffness"_a, "damping"_a, "dt"_a = 1e-3, "name"_a = "", "mu"_a = 0.7,
           "normal"_a = Vector3d::UnitZ(),
           "Ground of stiffness K (N/m) and damping D (N s/m) along normal (world axes); dt is the "
           "control period (s), the step of the penetration propagation.")
      .def("set_stiffness", &CompliantContact::set_stiffness, "K"_a, "D"_a,
           "Sets the ground's stiffness K (N/m, > 0) and damping D (N s/m, >= 0).")
      .def_prop_ro("stiffness", &CompliantContact::stiffness, "Ground stiffness K (N/m).")
      .def_prop_ro("damping", &CompliantContact::damping, "Ground damping D (N s/m).")
      .def_prop_ro("dt", &CompliantContact::dt, "Control period (s): the step of the penetration propagation.")
      .def_prop_rw("horizon", &CompliantContact::horizon, &CompliantContact::set_horizon,
                   "Preview horizon T >= dt (s) of the force law: f_n = K (eps + T eps_dot + T^2 "
                   "eps_ddot) + D (eps_dot + T eps_ddot). dt (default) is the one-tick model; a "
                   "longer T moves the contact towards the rigid one.")
      .def("set_penetration", &CompliantContact::set_penetration, "penetration"_a, "rate"_a = 0.0,
           "Sets the propagated penetration state (m, m/s).")
      .def_prop_ro("penetration", &CompliantContact::penetration,
                   "The propagated penetration eps_{k-1} (m) after the last solve.")
      .def_prop_ro("penetration_rate", &CompliantContact::penetration_rate,
                   "The propagated penetration rate (eps_{k-1} - eps_{k-2}) / dt (m/s).")
      .def("model_force", &CompliantContact::model_force, "penetration"_a, "rate"_a,
           "Normal force (N) the ground model gives for a penetration (m) and rate (m/s): K penetration "
           "+ D rate.");
}

}  // namespace wbid::python
