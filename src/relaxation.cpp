#include "wbid/relaxation.hpp"

#include <algorithm>

namespace wbid {

void Relaxation::relax(const QpProblem& qp, int hard_eq, const std::vector<RowBlock>& blocks,
                       const Constraint* keep, const RelaxationSettings& settings) {
  n_ = qp.n();
  soft_rows_.clear();
  for (const RowBlock& block : blocks)
    if (block.constraint && block.constraint != keep)
      for (int r = 0; r < block.size; ++r) soft_rows_.push_back(block.start + r);
  const int ns = num_slacks(), n_soft_eq = qp.n_eq() - hard_eq;
  relaxed_.resize(n_ + ns, hard_eq, qp.n_in());

  // Costs: the hard problem's, the contact rows' and the slacks'.
  contact_A_ = qp.A.bottomRows(n_soft_eq);
  contact_b_ = qp.b.tail(n_soft_eq);
  relaxed_.H.topLeftCorner(n_, n_) = qp.H;
  relaxed_.g.head(n_) = qp.g;
  const double wc = 2.0 * settings.contact_weight;
  relaxed_.H.topLeftCorner(n_, n_).noalias() += wc * contact_A_.transpose() * contact_A_;
  relaxed_.g.head(n_).noalias() -= wc * contact_A_.transpose() * contact_b_;
  relaxed_.H.diagonal().tail(ns).setConstant(2.0 * settings.constraint_weight);

  relaxed_.A.leftCols(n_) = qp.A.topRows(hard_eq);
  relaxed_.b = qp.b.head(hard_eq);
  relaxed_.C.leftCols(n_) = qp.C;
  relaxed_.l = qp.l;
  relaxed_.u = qp.u;
  for (int k = 0; k < ns; ++k) {
    const int r = soft_rows_[k];
    relaxed_.C(r, n_ + k) = 1.0;
    if (relaxed_.l[r] > relaxed_.u[r])  // conflicting bounds (joint limits): anywhere between them
      std::swap(relaxed_.l[r], relaxed_.u[r]);
  }
}

double Relaxation::contact_residual(const VectorXd& y) const {
  if (contact_b_.size() == 0) return 0.0;
  return (contact_A_ * y.head(n_) - contact_b_).cwiseAbs().maxCoeff();
}

double Relaxation::max_slack(const VectorXd& y) const {
  return num_slacks() ? y.tail(num_slacks()).cwiseAbs().maxCoeff() : 0.0;
}

}  // namespace wbid
