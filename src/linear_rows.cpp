#include "wbid/linear_rows.hpp"

#include <algorithm>
#include <cmath>

namespace wbid {

void LinearRows::resize(int rows, int nqdd, int ntau, int nf) {
  selection_block = Selection::None;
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
