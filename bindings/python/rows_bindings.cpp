// The objects a task written in Python works with: the rows it fills (LinearRows) and the active
// contacts it is given (ContactSet).
#include <cmath>

#include "bindings.hpp"

namespace wbid::python {

namespace {
void check_rows(const LinearRows& r, const char* what, Eigen::Index rows) {
  if (rows != r.rows())
    throw nb::value_error(("wbid: LinearRows." + std::string(what) + " has " + std::to_string(rows) +
                           " rows, the rows were sized for " + std::to_string(r.rows()) + " (resize first)")
                              .c_str());
}
}  // namespace

void bind_rows(nb::module_& m) {
  nb::class_<LinearRows>(
      m, "LinearRows",
      "Rows affine in the control variables: lower <= A_qdd qdd + A_tau tau + A_f f <= upper "
      "(a cost row has lower == upper == b). A block with 0 columns is absent. Getters return "
      "copies; setters copy into the rows, whose row count resize() sets.")
      .def(nb::init<>(), "Empty rows (0 rows, blocks of 0 columns); resize() before filling them.")
      .def("resize", &LinearRows::resize, "rows"_a, "nqdd"_a, "ntau"_a, "nf"_a,
           "Sizes the blocks (nqdd = nv or 0, ntau = na or 0, nf = contacts.nf or 0) and zeroes "
           "them; the bounds become -inf and +inf (ValueError for a negative size).")
      .def("set_target", &LinearRows::set_target, "b"_a, "Cost rows: lower = upper = b.")
      .def_prop_ro("rows", &LinearRows::rows, "Number of rows (set by resize).")
      .def_prop_rw(
          "A_qdd", [](const LinearRows& r) { return r.A_qdd; },
          [](LinearRows& r, const MatrixXd& A) { check_rows(r, "A_qdd", A.rows()); r.A_qdd = A; },
          "Block on qdd (rows x nv, or rows x 0).")
      .def_prop_rw(
          "A_tau", [](const LinearRows& r) { return r.A_tau; },
          [](LinearRows& r, const MatrixXd& A) { check_rows(r, "A_tau", A.rows()); r.A_tau = A; },
          "Block on tau (rows x na, or rows x 0).")
      .def_prop_rw(
          "A_f", [](const LinearRows& r) { return r.A_f; },
          [](LinearRows& r, const MatrixXd& A) { check_rows(r, "A_f", A.rows()); r.A_f = A; },
          "Block on the contact forces (rows x contacts.nf, or rows x 0).")
      .def_prop_rw(
          "lower", [](const LinearRows& r) { return r.lower; },
          [](LinearRows& r, const VectorXd& x) { check_rows(r, "lower", x.size()); r.lower = x; },
          "Lower bounds (the target b of a cost row).")
      .def_prop_rw(
          "upper", [](const LinearRows& r) { return r.upper; },
          [](LinearRows& r, const VectorXd& x) { check_rows(r, "upper", x.size()); r.upper = x; },
          "Upper bounds (== lower for a cost row).")
      .def_prop_ro("b", [](const LinearRows& r) { return r.b(); }, "Target of cost rows (== lower).")
      .def_prop_rw("weight_scale", [](const LinearRows& r) { return r.weight_scale; },
                   [](LinearRows& r, double s) {
                     if (!std::isfinite(s) || s < 0) throw nb::value_error("wbid: weight_scale must be finite and >= 0");
                     r.weight_scale = s;
                   },
                   "Multiplies the task's weight (rows stated in the task's own units).")
      .def_prop_ro("is_selection", &LinearRows::is_selection,
                   "Unit rows selecting single variables (regularisation tasks) instead of dense blocks.")
      .def_prop_ro("selection", [](const LinearRows& r) { return r.selection; },
                   "Index of the variable each unit row selects (-1: an empty row).");

  nb::class_<ContactSet>(m, "ContactSet",
                         "The active contacts, each with the offset of its force variables in f.")
      .def("__len__", &ContactSet::size, "Number of active contacts.")
      .def("__getitem__",
           [](const ContactSet& s, int i) {
             if (i < 0) i += s.size();
             if (i < 0 || i >= s.size()) throw nb::index_error("wbid: contact index out of range");
             return s.pointer(i);
           },
           "The i-th active contact (a negative i counts from the end); IndexError out of range.")
      .def("__contains__", &ContactSet::contains, "name"_a, "Whether a contact of that name is active.")
      .def_prop_ro("names",
                   [](const ContactSet& s) {
                     std::vector<std::string> names;
                     for (int i = 0; i < s.size(); ++i) names.push_back(s[i].name());
                     return names;
                   },
                   "Names of the active contacts, in the order of their force variables in f.")
      .def("offset",
           [](const ContactSet& s, int i) {
             if (i < 0 || i >= s.size()) throw nb::index_error("wbid: contact index out of range");
             return s.offset(i);
           },
           "i"_a, "Offset of contact i's force variables in f.")
      .def_prop_ro("nf", &ContactSet::nf, "Number of force variables.")
      .def_prop_ro("motion_rows", &ContactSet::motion_rows, "Number of contact motion rows.");
}

}  // namespace wbid::python
