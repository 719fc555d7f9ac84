#include "wbid/linear_rows.hpp"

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

void LinearRows::set_target(const Eigen::Ref<const VectorXd>& b) {
  lower = b;
  upper = b;
}

}  // namespace wbid
