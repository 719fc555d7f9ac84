#pragma once
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include "wbid/wbid.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace wbid::python {
void bind_robot(nb::module_& m);
void bind_rows(nb::module_& m);
void bind_tasks(nb::module_& m);
void bind_contacts(nb::module_& m);
void bind_controller(nb::module_& m);
void bind_mpc(nb::module_& m);
}  // namespace wbid::python
