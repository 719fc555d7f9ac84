#include "wbid/linear_rows.hpp"

namespace wbid {

void LinearRows::resize(int rows, int nqdd, int ntau, int nf) {
  A_qdd.setZero(rows, nqdd);
  A_tau.setZero(rows, ntau);
  A_f.setZero(rows, nf);
  lower.setConstant(rows, -kInfinity);
  upper.setConstant(rows, kInfinity);
}

void LinearRows::set_target(const Eigen::Ref<const VectorXd>& b) {
  lower = b;
  upper = b;
}

}  // namespace wbid
