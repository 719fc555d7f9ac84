#include "wbid/linear_rows.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wbid {

void LinearRows::resize(int rows, int nqdd, int ntau, int nf) {
  if (rows < 0 || nqdd < 0 || ntau < 0 || nf < 0)  // a task written by a user (Python) sizes them
    throw std::invalid_argument("wbid: LinearRows.resize(" + std::to_string(rows) + ", " + std::to_string(nqdd) +
                                ", " + std::to_string(ntau) + ", " + std::to_string(nf) + "): sizes must be >= 0");
  selection_block = Selection::None;
  weight_scale = 1.0;
  A_qdd.setZero(rows, nqdd);
  A_tau.setZero(rows, ntau);
  A_f.setZero(rows, nf);
  lower.setConstant(rows, -kInfinity);
  upper.setConstant(rows, kInfinity);
}

void LinearRows::resize_selection(int rows, Selection block) {
  resize(rows, 0, 0, 0);
  selection_block = block;
  selection.setConstant(rows, -1);
}

void LinearRows::check_shape(const std::string& owner, int nv, int na, int nf) const {
  const Eigen::Index n = lower.size();
  auto fail = [&](const std::string& what) {
    throw std::logic_error("wbid: the rows of '" + owner + "' are malformed: " + what);
  };
  if (upper.size() != n) fail("lower and upper bounds differ in size");
  auto block = [&](const MatrixXd& A, int cols, const char* name) {
    if (A.cols() != 0 && (A.cols() != cols || A.rows() != n))
      fail(std::string(name) + " is " + std::to_string(A.rows()) + " x " + std::to_string(A.cols()) +
           ", expected " + std::to_string(n) + " x " + std::to_string(cols));
  };
  block(A_qdd, nv, "the qdd block");
  block(A_tau, na, "the tau block");
  block(A_f, nf, "the force block");
  if (!is_selection()) return;
  const int size = selection_block == Selection::Qdd ? nv : selection_block == Selection::Tau ? na : nf;
  if (selection.size() != n) fail("the selection and the bounds differ in size");
  for (Eigen::Index i = 0; i < n; ++i)
    if (selection[i] < -1 || selection[i] >= size)
      fail("row " + std::to_string(i) + " selects variable " + std::to_string(selection[i]) + " of a block of " +
           std::to_string(size));
}

double LinearRows::max_violation(const VectorXd& qdd, const VectorXd& tau, const VectorXd& f) const {
  const VectorXd& block = selection_block == Selection::Tau ? tau : selection_block == Selection::F ? f : qdd;
  double worst = -kInfinity;
  for (int i = 0; i < rows(); ++i) {
    double value = 0.0;
    if (is_selection()) {
      if (selection[i] < 0) continue;
      value = block[selection[i]];
    } else {
      if (A_qdd.cols()) value += A_qdd.row(i).dot(qdd);
      if (A_tau.cols()) value += A_tau.row(i).dot(tau);
      if (A_f.cols()) value += A_f.row(i).dot(f);
    }
    if (std::isfinite(lower[i])) worst = std::max(worst, (lower[i] - value) / (1.0 + std::abs(lower[i])));
    if (std::isfinite(upper[i])) worst = std::max(worst, (value - upper[i]) / (1.0 + std::abs(upper[i])));
  }
  return worst;
}

void LinearRows::set_target(const Eigen::Ref<const VectorXd>& b) {
  lower = b;
  upper = b;
}

}  // namespace wbid
