#include "bindings.hpp"

NB_MODULE(_wbid, m) {
  m.doc() = "wbid: whole-body inverse dynamics (compiled core)";
  wbid::python::bind_robot(m);
  wbid::python::bind_rows(m);
  wbid::python::bind_tasks(m);
  wbid::python::bind_contacts(m);
  wbid::python::bind_controller(m);
  wbid::python::bind_mpc(m);
}
