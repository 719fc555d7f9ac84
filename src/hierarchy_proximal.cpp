// The hierarchy's fallback for a level the active set cannot certify (and the feasible start of
// level 0): the level's QP with the backend, made definite by a proximal term in the directions
// its equality rows leave flat, iterated to an exact minimiser (proximal point).
#include <algorithm>
#include <limits>

#include "wbid/hierarchy.hpp"

namespace wbid {

QpStatus HierarchySolver::proximal_solve(Work& w, const HierarchyLevel& level, LevelReport& report, int steps) {
  factor_level_rows(w, level);
  const int r = r_, p = level.in_rows(), m = level.eq_rows(), flat = r - w.rank;
  if (m > 0) {  // Q of (En)ᵀ P = Q R: its last `flat` columns are the flat directions
    w.Q.resize(r, r);
    w.hh.resize(r);
    w.qr.householderQ().evalTo(w.Q, w.hh);
  }
  QpProblem& qp = w.qp;
  // ‖En u − er‖² + Σ w s², halved (½ yᵀ H y + gᵀ y), and a proximal term in the flat directions.
  qp.H.setZero(r + p, r + p);
  qp.g.setZero(r + p);
  auto Huu = qp.H.topLeftCorner(r, r);
  Huu.selfadjointView<Eigen::Lower>().rankUpdate(w.En.transpose(), 2.0);
  double curvature = 1.0;
  for (int i = 0; i < r; ++i) curvature = std::max(curvature, Huu(i, i));
  for (int i = 0; i < p; ++i) curvature = std::max(curvature, 2.0 * level.slack_weight[i]);
  const double lambda = kProximal * curvature;
  if (flat > 0 && m > 0)
    Huu.selfadjointView<Eigen::Lower>().rankUpdate(w.Q.rightCols(flat), lambda);
  else if (flat > 0)
    Huu.diagonal().array() += lambda;
  Huu.triangularView<Eigen::StrictlyUpper>() = Huu.transpose();
  for (int i = 0; i < p; ++i) qp.H(r + i, r + i) = 2.0 * level.slack_weight[i];
  qp.g.head(r).noalias() = -2.0 * w.En.transpose() * w.er;

  if (!w.solver) w.solver = make_solver(solver_name_);
  // Proximal point: min f(u) + λ/2 ‖Zᵀ(u − u_j)‖² (Z the flat directions, u_j the last iterate)
  // converges to a minimiser of f, exact in the directions f leaves flat too, while each QP
  // stays definite and well conditioned. Without flat directions: one solve.
  w.g0 = qp.g.head(r);
  w.center.setZero(r);
  double lam = lambda, previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < (flat > 0 ? steps : 1); ++it) {
    w.solver->solve(qp, w.result);
    report.iterations += w.result.iterations;
    if (w.result.status != QpStatus::Solved) return w.result.status;
    const auto u = w.result.y.head(r);
    const double step = (u - w.center).cwiseAbs().maxCoeff();
    w.center = u;
    if (step <= kProximalTolerance * (1.0 + w.center.cwiseAbs().maxCoeff())) break;
    // Slow progress (the proximal term dominates a weakly curved direction): a weaker term.
    if (step > 0.3 * previous && lam > kMinProximal * curvature) {
      const double next = std::max(0.1 * lam, kMinProximal * curvature);
      if (m > 0) {
        Huu.selfadjointView<Eigen::Lower>().rankUpdate(w.Q.rightCols(flat), next - lam);
        Huu.triangularView<Eigen::StrictlyUpper>() = Huu.transpose();
      } else {
        Huu.diagonal().array() += next - lam;
      }
      lam = next;
    }
    previous = step;
    if (m > 0) {
      w.flat_center.resize(flat);
      w.flat_center.noalias() = w.Q.rightCols(flat).transpose() * w.center;
      qp.g.head(r) = w.g0;
      qp.g.head(r).noalias() -= lam * w.Q.rightCols(flat) * w.flat_center;
    } else {
      qp.g.head(r) = w.g0 - lam * w.center;
    }
  }
  report.active_rows = static_cast<int>((w.result.active.array() != 0).count());
  return QpStatus::Solved;
}

}  // namespace wbid
