#include "wbid/hierarchy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "least_squares_active_set.hpp"
#include "reserve.hpp"

namespace wbid {

using detail::reserve;

namespace {
using Clock = std::chrono::steady_clock;
double micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
}  // namespace

void HierarchyLevel::resize(int eq_rows, int in_rows, int n) {
  E.resize(eq_rows, n);
  E.setZero();
  e.setZero(eq_rows);
  D.resize(in_rows, n);
  D.setZero();
  lower.setConstant(in_rows, -std::numeric_limits<double>::infinity());
  upper.setConstant(in_rows, std::numeric_limits<double>::infinity());
  slack_weight.setOnes(in_rows);
}

HierarchySolver::HierarchySolver(std::string solver) : solver_name_(std::move(solver)) {
  make_solver(solver_name_);  // throws for an unknown name
}

void HierarchySolver::set_tolerance(double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw std::invalid_argument("wbid: the hierarchy tolerance must be finite and >= 0");
  tolerance_ = tolerance;
}

bool HierarchySolver::setup_equalities(const QpProblem& hard) {
  const int n = hard.n(), m = hard.n_eq();
  if (m == 0) {
    if (identity_.rows() != n) identity_.setIdentity(n, n);
    N_ = &identity_;
    CN_ = &hard.C;
    cn_valid_ = true;
    r_ = n;
    x0_.setZero(n);
    return true;
  }
  // Aᵀ P = Q R: x = Q₁ a + Q₂ c with R₁₁ᵀ a = (Pᵀ b)₁ (the first `rank` rows) and N = Q₂.
  Work& w = eq_work_;
  w.Et = hard.A.transpose();
  w.qr.setThreshold(kRankThreshold);
  w.qr.compute(w.Et);
  const int rank = static_cast<int>(w.qr.rank());
  w.Q.resize(n, n);
  w.hh.resize(n);
  w.qr.householderQ().evalTo(w.Q, w.hh);
  w.er = w.qr.colsPermutation().transpose() * hard.b;
  auto a = w.er.head(rank);
  w.qr.matrixR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().transpose().solveInPlace(a);
  x0_.noalias() = w.Q.leftCols(rank) * a;
  w.N = w.Q.rightCols(n - rank);
  N_ = &w.N;
  cn_valid_ = false;  // (C N: computed where a level needs it, build_rows)
  r_ = n - rank;
  // Inconsistent equalities (e.g. contacts that ask the impossible): no level can hold them.
  reserve(row_values_, m);
  auto residual = row_values_.head(m);
  residual.noalias() = hard.A * x0_;
  residual -= hard.b;
  return residual.cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + hard.b.cwiseAbs().maxCoeff());
}

QpStatus HierarchySolver::solve(const QpProblem& hard, const std::vector<HierarchyLevel>& levels, int count,
                                VectorXd& x, std::vector<LevelReport>& reports) {
  n_ = hard.n();
  if (static_cast<int>(work_.size()) < count) work_.resize(count);
  if (static_cast<int>(reports.size()) != count) reports.resize(count);
  int in_total = 0;
  for (int k = 0; k < count; ++k) in_total += levels[k].in_rows() + (tolerance_ > 0 ? levels[k].eq_rows() : 0);
  reserve(F_, in_total, n_);
  reserve(F_lo_, in_total);
  reserve(F_hi_, in_total);
  fixed_ = 0;
  QpStatus status = QpStatus::Solved;
  if (!setup_equalities(hard)) status = QpStatus::Infeasible;
  for (int k = 0; k < count && status == QpStatus::Solved; ++k) {
    const auto t0 = Clock::now();
    const HierarchyLevel& level = levels[k];
    LevelReport& report = reports[k];
    report = LevelReport{};
    report.priority = level.priority;
    Work& w = work_[k];
    const QpStatus s = solve_level(w, hard, level, report, k + 1 == count);
    if (s != QpStatus::Solved && k == 0) status = s;  // the hard constraints have no solution
    report.solved = s == QpStatus::Solved;
    reserve(row_values_, level.eq_rows());  // (levels of other sizes: no reallocation)
    auto residual = row_values_.head(level.eq_rows());
    residual.noalias() = level.E * x0_;
    residual -= level.e;
    report.residual = residual.norm();
    report.violation = std::sqrt(violation(level));
    fix_inequalities(level);
    if (k + 1 == count) {
      // (the last level: no level below to confine)
    } else if (tolerance_ > 0) {
      fix_equalities(level);
    } else {
      factor_level_rows(w, level);
      shrink_null_space(w);
    }
    report.time = micros(t0, Clock::now());
  }
  if (status != QpStatus::Solved) {
    x.setZero(n_);
    return status;
  }
  x = x0_;
  return status;
}

QpStatus HierarchySolver::solve_level(Work& w, const QpProblem& hard, const HierarchyLevel& level,
                                      LevelReport& report, bool last) {
  const int r = r_, p = level.in_rows(), m = level.eq_rows();
  w.factored = false;  // En and its QR: only where needed (factor_level_rows)
  if (r == 0 || (m == 0 && p == 0)) {  // nothing left to choose
    w.En.resize(0, r);
    w.factored = true;
    w.rank = 0;
    return QpStatus::Solved;
  }
  const MatrixXd& N = *N_;
  w.er.resize(m);
  w.er.noalias() = level.E * x0_;
  w.er = level.e - w.er;
  // Last tick bound no row: the level's least-squares step, from the QR the null space needs
  // anyway (not the last level's), if it still binds none.
  if (!last && w.active_set && w.active_set->active_rows() == 0) {
    factor_level_rows(w, level);
    if (unconstrained_step(w, hard, level)) {
      report.iterations = 1;
      return QpStatus::Solved;
    }
  }
  const int n_in = hard.n_in() + fixed_ + p;
  const bool sized = w.solver && w.qp.n() == r + p && w.qp.n_in() == n_in;
  build_rows(w, hard, level);
  if (!w.active_set) w.active_set = std::make_shared<detail::LeastSquaresActiveSet>();
  detail::LeastSquaresActiveSet& active_set = *w.active_set;
  // The cost in least-squares form over y = (u, s): ‖E (x0 + N u) − e‖² + Σ w s².
  w.sqrt_w = level.slack_weight.cwiseSqrt();
  detail::LeastSquaresCost& cost = active_set.cost();
  cost.Ex = &level.E;
  cost.N = N_ == &identity_ ? nullptr : N_;
  cost.sqrt_w = &w.sqrt_w;
  cost.m = m, cost.r = r, cost.p = p;
  w.ey.setZero(m + p);
  w.ey.head(m) = w.er;
  auto certified = [&](const VectorXd& y) {
    report.iterations += active_set.iterations();
    report.active_rows = active_set.active_rows();
    x0_.noalias() += N * y.head(r);
    return QpStatus::Solved;
  };
  // The last tick's binding rows, if they still certify the optimum (the common tick).
  w.y.resize(r + p);
  if (sized && active_set.solve_from_last(cost, w.ey, w.qp.C, w.qp.l, w.qp.u, w.y)) return certified(w.y);
  // Else from a feasible start: the levels above's solution (this level's rows at their
  // violation there), whose binding rows are mostly this level's; the level's QP with a proximal
  // term, once, when that point is not feasible (level 0) or on the shape's first tick (it sizes
  // the fallback's solver: no allocation later).
  w.y.setZero(r + p);
  w.y.tail(p) = -w.qp.l.tail(p).cwiseMax(0.0).cwiseMin(w.qp.u.tail(p));  // −s = clamp(0, l, u)
  bool start = sized;
  for (int i = 0; start && i < n_in - p; ++i)
    start = w.qp.l[i] <= 1e-9 * (1.0 + std::abs(w.qp.l[i])) && w.qp.u[i] >= -1e-9 * (1.0 + std::abs(w.qp.u[i]));
  if (!start && proximal_solve(w, level, report, 1) == QpStatus::Solved) w.y = w.result.y;
  if (active_set.solve(cost, w.ey, w.qp.C, w.qp.l, w.qp.u, w.y, 3 * (n_in + r + p) + 10)) return certified(w.y);
  // Not certified (degenerate rows cycling): the proximal iterations, exact but slower.
  report.iterations += active_set.iterations();
  const QpStatus s = proximal_solve(w, level, report, kMaxProximalSteps);
  if (s != QpStatus::Solved) return s;
  x0_.noalias() += N * w.center;
  return s;
}

bool HierarchySolver::unconstrained_step(Work& w, const QpProblem& hard, const HierarchyLevel& level) {
  // Independent rows (rank = m): (En)ᵀ P = Q R, so En u = er for u = Q [R₁₁⁻ᵀ Pᵀ er; 0], the
  // minimum-norm step (the flat directions held); kept when it leaves every row within bounds,
  // as then no row binds at the level's optimum (its QP is convex).
  const int m = level.eq_rows(), r = r_;
  if (m == 0 || w.rank != m) return false;
  reserve(w.u, r);
  auto u = w.u.head(r);
  u.setZero();
  auto c = u.head(m);
  c.noalias() = w.qr.colsPermutation().transpose() * w.er;
  w.qr.matrixR().topLeftCorner(m, m).triangularView<Eigen::Upper>().transpose().solveInPlace(c);
  reserve(w.scratch, n_);
  const MatrixXd& h = w.qr.matrixQR();
  for (int k = m - 1; k >= 0; --k)  // u ← Q u, Q = H₀ ⋯ H_{m−1}
    u.segment(k, r - k).applyHouseholderOnTheLeft(h.col(k).tail(r - k - 1), w.qr.hCoeffs()[k], w.scratch.data());
  reserve(w.dx, n_);
  auto x = w.dx.head(n_);
  x = x0_;
  x.noalias() += *N_ * u;
  auto within = [&](const Eigen::Ref<const MatrixXd>& rows, const Eigen::Ref<const VectorXd>& lo,
                    const Eigen::Ref<const VectorXd>& hi) {
    const int k = static_cast<int>(rows.rows());
    reserve(w.values, k);
    auto values = w.values.head(k);
    values.noalias() = rows * x;
    for (int i = 0; i < k; ++i)
      if (values[i] < lo[i] - 1e-9 * (1.0 + std::abs(lo[i])) || values[i] > hi[i] + 1e-9 * (1.0 + std::abs(hi[i])))
        return false;
    return true;
  };
  if (!within(hard.C, hard.l, hard.u) || !within(F_.topRows(fixed_), F_lo_.head(fixed_), F_hi_.head(fixed_)) ||
      !within(level.D, level.lower, level.upper))
    return false;
  x0_ = x;
  return true;
}

void HierarchySolver::factor_level_rows(Work& w, const HierarchyLevel& level) {
  if (w.factored) return;
  w.factored = true;
  const int r = r_, m = level.eq_rows();
  // The level's rows on u (En = E N) and the directions they leave flat: null(En), from (En)ᵀ P =
  // Q R (its last r − rank columns of Q; all of u without equality rows).
  w.En.resize(m, r);
  if (N_ == &identity_)
    w.En = level.E;
  else
    w.En.noalias() = level.E * *N_;
  w.rank = 0;
  if (m > 0) {
    w.Et = w.En.transpose();
    w.qr.setThreshold(kRankThreshold);
    w.qr.compute(w.Et);
    w.rank = static_cast<int>(w.qr.rank());
  }
}

void HierarchySolver::build_rows(Work& w, const QpProblem& hard, const HierarchyLevel& level) {
  // Rows over y = (u, s): the hard inequalities, the levels above's, this level's (with its slacks).
  const MatrixXd& N = *N_;
  const int r = r_, p = level.in_rows();
  const bool identity = N_ == &identity_;
  w.Dn.resize(p, r);
  w.FN.resize(fixed_, r);
  if (identity) {
    w.Dn = level.D;
    w.FN = F_.topRows(fixed_);
  } else {
    w.Dn.noalias() = level.D * N;
    w.FN.noalias() = F_.topRows(fixed_) * N;
  }
  QpProblem& qp = w.qp;
  // (H and g: proximal_solve's; the active set reads the rows only)
  const int n_in = hard.n_in() + fixed_ + p;
  qp.C.setZero(n_in, r + p);
  qp.l.resize(n_in);
  qp.u.resize(n_in);
  int row = 0;
  auto bounds = [&](const Eigen::Ref<const MatrixXd>& rows_x, const Eigen::Ref<const MatrixXd>& rows_u,
                    const Eigen::Ref<const VectorXd>& lo, const Eigen::Ref<const VectorXd>& hi) {
    const int k = static_cast<int>(rows_u.rows());
    if (k == 0) return;
    qp.C.block(row, 0, k, r) = rows_u;
    auto shift = qp.l.segment(row, k);  // rows·x0, then the bounds minus it
    shift.noalias() = rows_x * x0_;
    qp.u.segment(row, k) = hi - shift;
    qp.l.segment(row, k) = lo - shift;
    row += k;
  };
  if (!cn_valid_) {
    w.CN.resize(hard.n_in(), r);
    if (hard.n_in() > 0) w.CN.noalias() = hard.C * N;
    CN_ = &w.CN;
    cn_valid_ = true;
  }
  bounds(hard.C, *CN_, hard.l, hard.u);
  bounds(F_.topRows(fixed_), w.FN, F_lo_.head(fixed_), F_hi_.head(fixed_));
  const int own = row;
  bounds(level.D, w.Dn, level.lower, level.upper);
  for (int i = 0; i < p; ++i) qp.C(own + i, r + i) = -1.0;
}

double HierarchySolver::violation(const HierarchyLevel& level) {
  const int p = level.in_rows();
  if (p == 0) return 0.0;
  reserve(slack_, p);
  auto slack = slack_.head(p);
  slack.noalias() = level.D * x0_;
  double sum = 0;
  for (int i = 0; i < p; ++i) {
    const double v = slack[i] - std::clamp(slack[i], level.lower[i], level.upper[i]);
    slack[i] = v;
    sum += level.slack_weight[i] * v * v;
  }
  return sum;  // slack_ keeps the violations for fix_inequalities
}

void HierarchySolver::fix_inequalities(const HierarchyLevel& level) {
  // The optimal set of the level: its rows within their bounds shifted by the (unique) optimal
  // violation s* (computed into slack_ by violation()).
  const int p = level.in_rows();
  if (p == 0) return;
  F_.middleRows(fixed_, p) = level.D;
  F_lo_.segment(fixed_, p) = level.lower + slack_.head(p);
  F_hi_.segment(fixed_, p) = level.upper + slack_.head(p);
  fixed_ += p;
}

void HierarchySolver::fix_equalities(const HierarchyLevel& level) {
  // The level's equality rows at their values t = E x0 (row_values_ + e, from solve()), within
  // ± tolerance (1 + |t|): bands for the levels below instead of a null space.
  const int m = level.eq_rows();
  if (m == 0) return;
  F_.middleRows(fixed_, m) = level.E;
  for (int i = 0; i < m; ++i) {
    const double t = row_values_[i] + level.e[i], band = tolerance_ * (1.0 + std::abs(t));
    F_lo_[fixed_ + i] = t - band;
    F_hi_[fixed_ + i] = t + band;
  }
  fixed_ += m;
}

void HierarchySolver::shrink_null_space(Work& w) {
  // null(En): N Q's last r − rank columns, Q = H₀ ⋯ H_{rank−1} the reflectors of (En)ᵀ's QR
  // (applied on the right: a few rank-one updates instead of forming Q and a product); the hard
  // rows in the new basis the same way, C N Q (not C times the new N).
  if (r_ == 0 || w.En.rows() == 0 || w.En.cols() != r_ || w.rank == 0) return;
  const int rank = w.rank, r = r_;
  const MatrixXd& h = w.qr.matrixQR();
  auto rotate = [&](const MatrixXd& rows, MatrixXd& scratch, MatrixXd& out) {
    if (rows.rows() == 0) {
      out.resize(0, r - rank);
      return;
    }
    scratch = rows;
    reserve(w.scratch, static_cast<int>(rows.rows()));
    for (int k = 0; k < rank; ++k)
      scratch.rightCols(r - k).applyHouseholderOnTheRight(h.col(k).tail(r - k - 1), w.qr.hCoeffs()[k],
                                                          w.scratch.data());
    out = scratch.rightCols(r - rank);
  };
  rotate(*N_, w.NQ, w.N);
  // C N kept up to date by the same reflectors where that is cheaper than C times the new N
  // (a wide x, few rows fixed per level); else computed again when a level needs it.
  cn_valid_ = cn_valid_ && 4 * rank < n_;
  if (cn_valid_) {
    rotate(*CN_, w.CNQ, w.CNnext);
    CN_ = &w.CNnext;
  }
  N_ = &w.N;
  r_ -= rank;
}

}  // namespace wbid
