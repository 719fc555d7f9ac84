#pragma once
// The trampolines that let a Python class derive from wbid.Task (PyTask: its size and kind given
// at construction, wbid.Task(name, dim, weight, inequality)) or wbid.Constraint (PyConstraint).
// compute() calls the Python method of the same name with the state, the contacts and the rows
// to fill (by reference: the rows are the formulation's own, so no copy is made on the C++ side).
#include <nanobind/trampoline.h>

#include "bindings.hpp"

namespace wbid::python {

/// Calls the Python object's compute(state, contacts, rows); a TypeError when it has none.
inline void call_python_compute(const nb::detail::trampoline& self, const std::string& kind,
                                const std::string& name, const RobotState& state,
                                const ContactSet& contacts, LinearRows& rows) {
  if (!nb::hasattr(self.base(), "compute"))
    throw nb::type_error(("wbid: " + kind + " '" + name + "' has no compute(state, contacts, rows): derive from "
                          "wbid." + (kind == "task" ? "Task (or wbid.PythonTask)" : "Constraint (or wbid.PythonConstraint)") +
                          " and define it")
                             .c_str());
  nb::detail::ticket ticket(self, "compute", nb::detail::str_hash("compute"), true);
  self.base().attr(ticket.key)(nb::cast(&state, nb::rv_policy::reference),
                               nb::cast(&contacts, nb::rv_policy::reference),
                               nb::cast(&rows, nb::rv_policy::reference));
}

/// A controller holding a Python object, held by a global of the module that defines the
/// object's class, forms a cycle through C++ that the garbage collector cannot see: at
/// interpreter exit nanobind would report those objects as leaked (they are freed with the
/// controller).
inline void quiet_leak_warnings() { nb::set_leak_warnings(false); }

/// The rows a task or a constraint computes at the controller's current state and active
/// contacts, the contacts' kinematics computed first as the controller's solve does (the
/// compute_rows of both).
template <typename TaskOrConstraint>
LinearRows rows_at(TaskOrConstraint& object, const Controller& controller) {
  const ContactSet& contacts = controller.contacts();
  for (int i = 0; i < contacts.size(); ++i) contacts.pointer(i)->compute(controller.state());
  LinearRows rows;
  object.compute(controller.state(), contacts, rows);
  return rows;
}

class PyTask : public Task {
 public:
  NB_TRAMPOLINE(Task);

  PyTask(std::string name, int dim, double weight, bool inequality)
      : Task(std::move(name), weight), dim_(dim), inequality_(inequality) {
    if (dim < 0) throw std::invalid_argument("wbid: task '" + this->name() + "': dim must be >= 0");
    quiet_leak_warnings();
  }

  int dim() const override { return dim_; }
  bool is_inequality() const override { return inequality_; }

  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override {
    call_python_compute(nb_trampoline, "task", name(), state, contacts, rows);
    if (rows.rows() != dim_)
      throw std::runtime_error("wbid: task '" + name() + "' filled " + std::to_string(rows.rows()) +
                               " rows, its dim is " + std::to_string(dim_));
  }

 private:
  int dim_;
  bool inequality_;
};

class PyConstraint : public Constraint {
 public:
  NB_TRAMPOLINE(Constraint);

  explicit PyConstraint(std::string name) : Constraint(std::move(name)) { quiet_leak_warnings(); }

  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override {
    call_python_compute(nb_trampoline, "constraint", name(), state, contacts, rows);
  }
};

}  // namespace wbid::python
