#include "bindings.hpp"

namespace wbid::python {

void bind_contacts(nb::module_& m) {
  nb::enum_<ConeApproximation>(m, "ConeApproximation",
                               "Inner pyramid (conservative, edges on the cone) or Outer (facets tangent).")
      .value("Inner", ConeApproximation::Inner)
      .value("Outer", ConeApproximation::Outer);
  nb::class_<FrictionCone>(m, "FrictionCone", "Linearised friction cone: a pyramid of >= 4 facets.")
      .def(nb::init<>())
      .def("__init__",
           [](FrictionCone* c, double mu, int facets, ConeApproximation approximation) {
             new (c) FrictionCone{mu, facets, approximation};
             c->validate();
           },
           "mu"_a, "facets"_a = 4, "approximation"_a = ConeApproximation::Inner)
      .def_rw("mu", &FrictionCone::mu)
      .def_rw("facets", &FrictionCone::facets)
      .def_rw("approximation", &FrictionCone::approximation);

  nb::class_<Contact>(m, "Contact",
                      "Rigid contact: J qdd + Jdot qd = -kp e - kd edot, forces in world axes.")
      .def_prop_ro("name", &Contact::name)
      .def_prop_ro("frame_id", &Contact::frame_id)
      .def_prop_ro("motion_dim", &Contact::motion_dim)
      .def_prop_ro("force_dim", &Contact::force_dim)
      .def_prop_rw("friction_cone", &Contact::friction_cone, &Contact::set_friction_cone)
      .def_prop_rw("mu", [](const Contact& c) { return c.friction_cone().mu; },
                   &Contact::set_friction_coefficient)
      .def("set_normal_force_bounds", &Contact::set_normal_force_bounds, "min"_a, "max"_a,
           "Bounds on the total normal force (N); ramp max to 0 to release the contact smoothly.")
      .def_prop_ro("min_normal_force", &Contact::min_normal_force)
      .def_prop_ro("max_normal_force", &Contact::max_normal_force)
      .def("set_drift_gains", &Contact::set_drift_gains, "kp"_a, "kd"_a)
      .def("set_reference", &Contact::set_reference, "position"_a, "rotation"_a = Matrix3d::Identity())
      .def_prop_ro("normal", &Contact::normal);
  nb::class_<PointContact, Contact>(m, "PointContact", "Point contact: 3 force variables, 3 motion rows.")
      .def(nb::init<const RobotModel&, const std::string&, std::string, double, const Vector3d&>(),
           "robot"_a, "frame"_a, "name"_a = "", "mu"_a = 0.7, "normal"_a = Vector3d::UnitZ())
      .def("set_normal", &PointContact::set_normal, "normal"_a);
  nb::class_<SurfaceContact, Contact>(
      m, "SurfaceContact",
      "Flat surface contact (a sole): corner forces with friction cones, 6 motion rows; normal = frame z.")
      .def(nb::init<const RobotModel&, const std::string&, double, double, std::string, double>(),
           "robot"_a, "frame"_a, "length"_a, "width"_a, "name"_a = "", "mu"_a = 0.7)
      .def(nb::init<const RobotModel&, const std::string&, const std::vector<Vector3d>&, std::string, double>(),
           "robot"_a, "frame"_a, "points"_a, "name"_a = "", "mu"_a = 0.7);
}

}  // namespace wbid::python
