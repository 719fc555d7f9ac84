#include "wbid/contact_elimination.hpp"

namespace wbid {

namespace {
/// Whether an LU's pivots are all significant (|u_min| / |u_max| > 1e-9): a cheap, allocation-free
/// stand-in for a condition estimate (Eigen's rcond() allocates).
bool well_conditioned(const Eigen::PartialPivLU<MatrixXd>& lu) {
  const auto d = lu.matrixLU().diagonal().cwiseAbs();
  return d.minCoeff() > 1e-9 * d.maxCoeff();
}
}  // namespace

bool ContactElimination::setup(const RobotModel& robot, const ContactSet& contacts) {
  if (!robot.floating_base()) return false;
  const int nv = robot.nv();
  nb_ = robot.base_dofs();
  n_ = nv + contacts.nf();
  std::vector<char> is_basic(n_, 0);
  for (int k = 0; k < nb_; ++k) is_basic[k] = 1;
  legs_.assign(contacts.size(), Leg{});
  int row = nb_;
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (c.couples_force() || c.support().size() != c.motion_dim()) return false;
    Leg& leg = legs_[i];
    leg.row = row;
    leg.rows = c.motion_dim();
    leg.dofs = c.support();
    for (int k = 0; k < leg.dofs.size(); ++k) {
      if (is_basic[leg.dofs[k]]) return false;  // legs share a joint
      is_basic[leg.dofs[k]] = 1;
    }
    leg.AL.setZero(leg.rows, leg.rows);
    leg.E.setZero(leg.rows, nb_);
    leg.c.setZero(leg.rows);
    leg.lu = Eigen::PartialPivLU<MatrixXd>(leg.rows);
    row += leg.rows;
  }
  const int n_basic = row;  // = number of equalities
  nz_ = n_ - n_basic;
  basic_.resize(n_basic);
  free_.resize(nz_);
  int b = 0, f = 0;
  for (int k = 0; k < nb_; ++k) basic_[b++] = k;
  for (const Leg& leg : legs_)
    for (int k = 0; k < leg.dofs.size(); ++k) basic_[b++] = leg.dofs[k];
  for (int k = 0; k < n_; ++k)
    if (!is_basic[k]) free_[f++] = k;
  base_lu_ = Eigen::PartialPivLU<MatrixXd>(nb_);
  Mt_.setZero(nb_, nb_);
  A0N_.setZero(nb_, nz_);
  Zb_.setZero(nb_, nz_);
  X_.setZero(n_basic, nz_);
  bt_.setZero(nb_);
  qb0_.setZero(nb_);
  yB0_.setZero(n_basic);
  cb_.setZero(n_basic);
  return true;
}

bool ContactElimination::reduce(const QpProblem& qp, QpProblem& reduced) {
  const int nB = static_cast<int>(basic_.size()), n_in = qp.n_in();
  if (qp.n() != n_ || qp.n_eq() != nB) return false;
  // Legs: q̈_L = c − E q̈_b.
  Mt_ = qp.A.topLeftCorner(nb_, nb_);
  bt_ = qp.b.head(nb_);
  for (Leg& leg : legs_) {
    for (int a = 0; a < leg.rows; ++a)
      for (int k = 0; k < leg.rows; ++k) leg.AL(a, k) = qp.A(leg.row + a, leg.dofs[k]);
    leg.lu.compute(leg.AL);
    if (!well_conditioned(leg.lu)) return false;
    leg.E.noalias() = leg.lu.solve(qp.A.block(leg.row, 0, leg.rows, nb_));
    leg.c.noalias() = leg.lu.solve(qp.b.segment(leg.row, leg.rows));
    // Base rows: M̃ = A_0b − Σ A_0L E, b̃ = b_0 − Σ A_0L c.
    for (int k = 0; k < leg.rows; ++k) {
      const auto a0 = qp.A.col(leg.dofs[k]).head(nb_);
      Mt_.noalias() -= a0 * leg.E.row(k);
      bt_.noalias() -= a0 * leg.c[k];
    }
  }
  base_lu_.compute(Mt_);
  if (!well_conditioned(base_lu_)) return false;
  for (int k = 0; k < nz_; ++k) A0N_.col(k) = qp.A.col(free_[k]).head(nb_);
  qb0_.noalias() = base_lu_.solve(bt_);
  Zb_.noalias() = base_lu_.solve(A0N_);
  Zb_ *= -1.0;
  // y_B = y_B0 + X z.
  X_.topRows(nb_) = Zb_;
  yB0_.head(nb_) = qb0_;
  int r = nb_;
  for (const Leg& leg : legs_) {
    X_.middleRows(r, leg.rows).noalias() = -leg.E * Zb_;
    yB0_.segment(r, leg.rows) = leg.c;
    yB0_.segment(r, leg.rows).noalias() -= leg.E * qb0_;
    r += leg.rows;
  }
  // The QP in z: H_z = Xᵀ H_BB X + Xᵀ H_BN + H_NB X + H_NN, g_z = Xᵀ (g_B + H_BB y_B0) + g_N + H_NB y_B0.
  HBB_.resize(nB, nB);
  HBN_.resize(nB, nz_);
  HNN_.resize(nz_, nz_);
  gB_.resize(nB);
  gN_.resize(nz_);
  for (int a = 0; a < nB; ++a) {
    for (int b = 0; b < nB; ++b) HBB_(a, b) = qp.H(basic_[a], basic_[b]);
    for (int b = 0; b < nz_; ++b) HBN_(a, b) = qp.H(basic_[a], free_[b]);
    gB_[a] = qp.g[basic_[a]];
  }
  for (int a = 0; a < nz_; ++a) {
    for (int b = 0; b < nz_; ++b) HNN_(a, b) = qp.H(free_[a], free_[b]);
    gN_[a] = qp.g[free_[a]];
  }
  reduced.resize(nz_, 0, n_in);
  HX_.resize(nB, nz_);
  HX_.noalias() = HBB_ * X_;
  HX_ += HBN_;  // H_BB X + H_BN
  reduced.H = HNN_;
  reduced.H.noalias() += X_.transpose() * HX_;
  reduced.H.noalias() += HBN_.transpose() * X_;
  gB_.noalias() += HBB_ * yB0_;
  reduced.g = gN_;
  reduced.g.noalias() += X_.transpose() * gB_;
  reduced.g.noalias() += HBN_.transpose() * yB0_;
  // Inequalities: C_z = C_B X + C_N, bounds shifted by C_B y_B0. Rows on the free variables only
  // (friction cones on f) keep C_B = 0: skip them.
  reduced.C.setZero();
  reduced.l = qp.l;
  reduced.u = qp.u;
  for (int i = 0; i < n_in; ++i) {
    for (int a = 0; a < nB; ++a) cb_[a] = qp.C(i, basic_[a]);
    for (int a = 0; a < nz_; ++a) reduced.C(i, a) = qp.C(i, free_[a]);
    if (cb_.isZero(0.0)) continue;
    reduced.C.row(i).noalias() += cb_.transpose() * X_;
    const double shift = cb_.dot(yB0_);
    reduced.l[i] -= shift;
    reduced.u[i] -= shift;
  }
  return true;
}

void ContactElimination::expand(const QpProblem& qp, const QpResult& reduced, QpResult& result) const {
  result.status = reduced.status;
  result.iterations = reduced.iterations;
  result.active = reduced.active;
  result.y.resize(n_);
  for (int k = 0; k < nz_; ++k) result.y[free_[k]] = reduced.y[k];
  for (int a = 0; a < basic_.size(); ++a) result.y[basic_[a]] = yB0_[a] + X_.row(a).dot(reduced.y);
  result.objective = qp.objective(result.y);
}

}  // namespace wbid
