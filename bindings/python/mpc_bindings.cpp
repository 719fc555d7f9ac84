#include "bindings.hpp"

namespace wbid::python {

void bind_mpc(nb::module_& m) {
  nb::class_<ConvexMpcSettings>(m, "ConvexMpcSettings", "Settings of ConvexMpc (the single-rigid-body convex MPC).")
      .def(nb::init<>(), "Defaults: 10 steps of 0.03 s, mass 1 kg, identity inertia, mu 0.6.")
      .def_rw("horizon", &ConvexMpcSettings::horizon, "Steps of the horizon (>= 1).")
      .def_rw("dt", &ConvexMpcSettings::dt, "Step length (s, > 0).")
      .def_rw("mass", &ConvexMpcSettings::mass, "The robot's mass (kg).")
      .def_rw("inertia", &ConvexMpcSettings::inertia, "Inertia about the CoM, body frame (3 x 3, kg m^2).")
      .def_rw("mu", &ConvexMpcSettings::mu, "Friction coefficient: |f_x|, |f_y| <= mu f_z (a pyramid).")
      .def_rw("max_normal_force", &ConvexMpcSettings::max_normal_force, "Largest normal force per foot (N).")
      .def_rw("state_weights", &ConvexMpcSettings::state_weights,
              "Weights of [rpy; p; omega; v] (12) in the state cost.")
      .def_rw("force_weight", &ConvexMpcSettings::force_weight, "Weight of every force component (N^-2).")
      .def_rw("gravity", &ConvexMpcSettings::gravity, "g (m/s^2).")
      .def_rw("solver", &ConvexMpcSettings::solver, "QP backend (available_solvers()).");
  nb::class_<ConvexMpc>(
      m, "ConvexMpc",
      "Convex MPC on the single-rigid-body model (MIT Cheetah 3's), condensed into one dense QP over "
      "the feet's forces: state [rpy; p; omega (world); v] and gravity, forces in friction pyramids, "
      "zero in the air.")
      .def(nb::init<int, const ConvexMpcSettings&>(), "n_feet"_a, "settings"_a,
           "ValueError for a bad setting (see ConvexMpcSettings).")
      .def("solve", &ConvexMpc::solve, "x0"_a, "x_ref"_a, "contacts"_a, "feet"_a,
           "Plans from x0 (12: rpy, p, omega world, v) for x_ref (12 x horizon: steps 1..N), contacts "
           "(horizon x n_feet, 1 in contact) and the feet's world positions (3 x n_feet). Returns "
           "whether the QP was solved; ValueError for wrong sizes or non-finite inputs.")
      .def_prop_ro("forces", &ConvexMpc::forces, nb::rv_policy::copy,
                   "Planned forces (3 n_feet x horizon, world); column 0: apply now.")
      .def_prop_ro("predicted_states", &ConvexMpc::predicted_states, nb::rv_policy::copy,
                   "States the plan predicts (12 x horizon).")
      .def_prop_ro("qp", &ConvexMpc::qp, nb::rv_policy::copy, "The condensed QP of the last solve.")
      .def_prop_ro("n_feet", &ConvexMpc::n_feet, "Number of feet.")
      .def_prop_ro("build_time", &ConvexMpc::build_time, "Time to build the last QP (us).")
      .def_prop_ro("solve_time", &ConvexMpc::solve_time, "Time to solve the last QP (us).");
}

}  // namespace wbid::python
