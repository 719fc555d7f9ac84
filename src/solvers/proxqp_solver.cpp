#include "wbid/solvers/proxqp_solver.hpp"

#include <cmath>
#include <proxsuite/proxqp/dense/dense.hpp>

namespace wbid {

namespace pq = proxsuite::proxqp;

struct ProxQpSolver::Impl {
  std::unique_ptr<pq::dense::QP<double>> qp;
  int n = -1, n_eq = -1, n_in = -1;
  VectorXd l, u;
};

ProxQpSolver::ProxQpSolver() : impl_(std::make_unique<Impl>()) {}
ProxQpSolver::~ProxQpSolver() = default;

void ProxQpSolver::solve(const QpProblem& qp, QpResult& result) {
  Impl& s = *impl_;
  const int n = qp.n(), n_eq = qp.n_eq(), n_in = qp.n_in();
  // ProxQP's "no bound" is a large finite value.
  const double big = proxsuite::helpers::infinite_bound<double>::value();
  s.l = qp.l.cwiseMax(-big);
  s.u = qp.u.cwiseMin(big);
  const bool same_size = s.qp && n == s.n && n_eq == s.n_eq && n_in == s.n_in;
  if (!same_size) {
    s.qp = std::make_unique<pq::dense::QP<double>>(n, n_eq, n_in);
    auto& st = s.qp->settings;
    st.eps_abs = 1e-9;
    st.eps_rel = 0.0;
    st.eps_primal_inf = 1e-12;
    st.eps_dual_inf = 1e-12;
    st.max_iter = 1000;
    st.verbose = false;
    st.initial_guess = pq::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
    s.qp->init(qp.H, qp.g, qp.A, qp.b, qp.C, s.l, s.u);
    s.n = n, s.n_eq = n_eq, s.n_in = n_in;
  } else {
    s.qp->settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
    s.qp->update(qp.H, qp.g, qp.A, qp.b, qp.C, s.l, s.u);
  }
  s.qp->solve();
  const auto& res = s.qp->results;
  result.y = res.x;
  result.iterations = static_cast<int>(res.info.iter);
  result.active.setZero(n_in);
  // Active rows: at the bound (to the solver's accuracy) with a multiplier of that side's sign.
  const double zmax = n_in > 0 ? res.z.cwiseAbs().maxCoeff() : 0.0;
  for (int i = 0; i < n_in; ++i) {
    const double ci = qp.C.row(i).dot(res.x), z = res.z[i], ztol = 1e-12 * (1.0 + zmax);
    if (z > ztol && qp.u[i] - ci <= 1e-7 * (1.0 + std::abs(qp.u[i]))) result.active[i] = +1;
    if (z < -ztol && ci - qp.l[i] <= 1e-7 * (1.0 + std::abs(qp.l[i]))) result.active[i] = -1;
  }
  switch (res.info.status) {
    case pq::QPSolverOutput::PROXQP_SOLVED:
      result.status = res.x.allFinite() ? QpStatus::Solved : QpStatus::NumericalError;
      break;
    case pq::QPSolverOutput::PROXQP_MAX_ITER_REACHED: result.status = QpStatus::MaxIterations; break;
    case pq::QPSolverOutput::PROXQP_PRIMAL_INFEASIBLE:
    case pq::QPSolverOutput::PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE:
      result.status = QpStatus::Infeasible;
      break;
    default: result.status = QpStatus::NumericalError;
  }
  result.objective = qp.objective(res.x);
  if (result.status != QpStatus::Solved) s.n = -1;  // cold start after a failure
}

}  // namespace wbid
