#include "wbid/solvers/schur_reduction.hpp"

namespace wbid {

bool SchurReduction::reduce(const QpProblem& qp) {
  qp_ = nullptr;
  const int n = qp.n();
  if (qp.n_eq() > 0 || qp.n_in() == 0 || n == 0) return false;
  column_max_ = qp.C.cwiseAbs().colwise().maxCoeff().transpose();
  const int nu = static_cast<int>((column_max_.array() == 0.0).count());
  const int nc = n - nu;
  if (nu < kMinFreeVariables || nc == 0) return false;
  constrained_.resize(nc);  // no allocation while the sizes stay
  free_.resize(nu);
  for (int j = 0, c = 0, u = 0; j < n; ++j) {
    if (column_max_[j] == 0.0)
      free_[u++] = j;
    else
      constrained_[c++] = j;
  }
  Huu_.resize(nu, nu);
  V_.resize(nu, nc + 1);
  for (int k = 0; k < nu; ++k) {
    for (int a = 0; a < nu; ++a) Huu_(a, k) = qp.H(free_[a], free_[k]);
    for (int c = 0; c < nc; ++c) V_(k, c) = qp.H(free_[k], constrained_[c]);
    V_(k, nc) = qp.g[free_[k]];
  }
  llt_.compute(Huu_);
  if (llt_.info() != Eigen::Success) return false;
  // With H_uu = L Lᵀ and V = L⁻¹ [H_uc, g_u]: H_cu H_uu⁻¹ H_uc = V_Hᵀ V_H, H_cu H_uu⁻¹ g_u = V_Hᵀ V_g.
  llt_.matrixL().solveInPlace(V_);
  QpProblem& r = reduced_;
  if (r.n() != nc || r.n_in() != qp.n_in()) r.resize(nc, 0, qp.n_in());
  for (int b = 0; b < nc; ++b) {
    for (int a = b; a < nc; ++a) r.H(a, b) = qp.H(constrained_[a], constrained_[b]);
    r.g[b] = qp.g[constrained_[b]];
    r.C.col(b) = qp.C.col(constrained_[b]);
  }
  const auto VH = V_.leftCols(nc);
  r.H.selfadjointView<Eigen::Lower>().rankUpdate(VH.transpose(), -1.0);
  r.H.triangularView<Eigen::StrictlyUpper>() = r.H.transpose();
  r.g.noalias() -= VH.transpose() * V_.col(nc);
  r.l = qp.l;
  r.u = qp.u;
  qp_ = &qp;
  return true;
}

void SchurReduction::expand(const QpResult& reduced, QpResult& full) {
  const int nc = static_cast<int>(constrained_.size()), nu = static_cast<int>(free_.size());
  full.status = reduced.status;
  full.iterations = reduced.iterations;
  full.active = reduced.active;
  full.y.resize(nc + nu);
  // y_u = −H_uu⁻¹ (H_uc y_c + g_u) = −L⁻ᵀ (V_H y_c + V_g).
  w_ = V_.col(nc);
  w_.noalias() += V_.leftCols(nc) * reduced.y;
  llt_.matrixU().solveInPlace(w_);
  for (int c = 0; c < nc; ++c) full.y[constrained_[c]] = reduced.y[c];
  for (int k = 0; k < nu; ++k) full.y[free_[k]] = -w_[k];
  full.objective = qp_ ? qp_->objective(full.y) : reduced.objective;
}

}  // namespace wbid
