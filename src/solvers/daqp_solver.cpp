#include "wbid/solvers/daqp_solver.hpp"

#include <cmath>
#include <stdexcept>

#ifdef WBID_HAVE_DAQP
extern "C" {
#include <api.h>
#include <constants.h>
#include <types.h>
#include <utils.h>
}
#endif

namespace wbid {

#ifdef WBID_HAVE_DAQP
struct DaqpSolver::Impl {
  DAQPProblem problem{};
  DAQPWorkspace work{};
  DAQPSettings settings{};
  DAQPResult res{};
  bool ready = false;
  int n = -1, n_eq = -1, n_in = -1;
  MatrixXd H;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A;  // [A_eq; C]
  VectorXd f, bu, bl, x, lam;
  Eigen::VectorXi sense;

  void release() {
    if (!ready) return;
    work.settings = nullptr;  // ours, not DAQP's
    free_daqp_workspace(&work);
    free_daqp_ldp(&work);
    work = DAQPWorkspace{};
    ready = false;
  }
  ~Impl() { release(); }
};

DaqpSolver::DaqpSolver() : impl_(std::make_unique<Impl>()) {}
DaqpSolver::~DaqpSolver() = default;

void DaqpSolver::solve(const QpProblem& qp, QpResult& result) {
  qp.check_sizes();
  Impl& s = *impl_;
  const int n = qp.n(), n_eq = qp.n_eq(), n_in = qp.n_in(), m = n_eq + n_in;
  const bool same_shape = s.ready && n == s.n && n_eq == s.n_eq && n_in == s.n_in;
  if (!same_shape) {
    s.release();
    s.H.resize(n, n);
    s.A.resize(m, n);
    s.f.resize(n);
    s.bu.resize(m);
    s.bl.resize(m);
    s.x.setZero(n);
    s.lam.setZero(m);
    s.sense.setZero(m);
  }
  // The same H and constraint rows as the last solve (a proximal step, a new reference): DAQP
  // keeps its factorisations and updates the linear term and the bounds only.
  const bool same_matrices = same_shape && s.H == qp.H && s.A.topRows(n_eq) == qp.A && s.A.bottomRows(n_in) == qp.C;
  // DAQP's "no bound" is ±1e30.
  s.H = qp.H;
  s.f = qp.g;
  s.A.topRows(n_eq) = qp.A;
  s.A.bottomRows(n_in) = qp.C;
  s.bu.head(n_eq) = qp.b;
  s.bl.head(n_eq) = qp.b;
  s.bu.tail(n_in) = qp.u.cwiseMin(DAQP_INF);
  s.bl.tail(n_in) = qp.l.cwiseMax(-DAQP_INF);
  if (!same_shape) {
    s.sense.head(n_eq).setConstant(DAQP_ACTIVE + DAQP_IMMUTABLE);
    s.problem = DAQPProblem{};
    s.problem.n = n;
    s.problem.m = m;
    s.problem.ms = 0;
    s.problem.H = s.H.data();
    s.problem.f = s.f.data();
    s.problem.A = s.A.data();
    s.problem.bupper = s.bu.data();
    s.problem.blower = s.bl.data();
    s.problem.sense = s.sense.data();
    daqp_default_settings(&s.settings);
    s.settings.primal_tol = 1e-10;
    s.settings.eq_reduction = DAQP_EQ_REDUCTION_OFF;  // its generic elimination was slower here
    s.work.settings = &s.settings;
    const int flag = setup_daqp(&s.problem, &s.work, nullptr);
    s.ready = true;
    s.n = n, s.n_eq = n_eq, s.n_in = n_in;
    if (flag < 0) {
      result.status = flag == DAQP_EXIT_NONCONVEX ? QpStatus::NumericalError : QpStatus::Infeasible;
      result.y.setZero(n);
      result.active.setZero(n_in);
      s.release();
      return;
    }
  } else {
    // Same shape: new data, the working set of the last solve is the starting guess. When that
    // set is empty, DAQP first checks the unconstrained optimum (one Cholesky factorisation, no M):
    // the common case of a standing robot whose limits and cones are all slack.
    const int matrices = same_matrices ? 0 : DAQP_UPDATE_Rinv + DAQP_UPDATE_M;
    const int flag = daqp_update_ldp(matrices + DAQP_UPDATE_v + DAQP_UPDATE_d + DAQP_UPDATE_unconstrained,
                                     &s.work, &s.problem);
    if (flag < 0) {
      result.status = QpStatus::Infeasible;
      result.y.setZero(n);
      result.active.setZero(n_in);
      s.release();
      return;
    }
  }
  s.res.x = s.x.data();
  s.res.lam = s.lam.data();
  daqp_solve(&s.res, &s.work);
  result.y = s.x;
  result.iterations = s.res.iter;
  result.active.setZero(n_in);
  for (int i = 0; i < n_in; ++i) {
    const int sense = s.work.sense[n_eq + i];
    if (sense & DAQP_ACTIVE) result.active[i] = (sense & DAQP_LOWER) ? -1 : +1;
  }
  switch (s.res.exitflag) {
    case DAQP_EXIT_OPTIMAL:
    case DAQP_EXIT_OPTIMAL_INEXACT:
      result.status = s.x.allFinite() ? QpStatus::Solved : QpStatus::NumericalError;
      break;
    case DAQP_EXIT_INFEASIBLE: result.status = QpStatus::Infeasible; break;
    case DAQP_EXIT_ITERLIMIT: result.status = QpStatus::MaxIterations; break;
    default: result.status = QpStatus::NumericalError;
  }
  result.objective = qp.objective(s.x);
  if (result.status != QpStatus::Solved) s.release();  // cold start after a failure
}
#else
struct DaqpSolver::Impl {};
DaqpSolver::DaqpSolver() {
  throw std::invalid_argument("wbid: built without the DAQP backend (its sources could not be fetched)");
}
DaqpSolver::~DaqpSolver() = default;
void DaqpSolver::solve(const QpProblem&, QpResult&) {}
#endif

}  // namespace wbid
