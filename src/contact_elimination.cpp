#include "wbid/contact_elimination.hpp"

namespace wbid {

namespace {
/// Whether an LU's pivots are all significant (|u_min| / |u_max| > 1e-9): a cheap, allocation-free
/// stand-in for a condition estimate (Eigen's rcond() allocates).
template <typename LU>
bool well_conditioned(const LU& lu) {
  const auto d = lu.matrixLU().diagonal().cwiseAbs();
  return d.minCoeff() > 1e-9 * d.maxCoeff();
}
}  // namespace

bool ContactElimination::setup(const RobotModel& robot, const ContactSet& contacts) {
  if (!robot.floating_base() || robot.base_dofs() != 6) return false;
  const int nv = robot.nv();
  nb_ = robot.base_dofs();
  n_ = nv + contacts.nf();
  std::vector<char> is_basic(n_, 0);
  for (int k = 0; k < nb_; ++k) is_basic[k] = 1;
  legs_.assign(contacts.size(), Leg{});
  int row = nb_;
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (c.couples_force() || c.support().size() != c.motion_dim() || c.motion_dim() > 6) return false;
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
    leg.lu = Eigen::PartialPivLU<LegMatrix>(leg.rows);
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
  z_index_.setConstant(n_, -1);
  basic_index_.setConstant(n_, -1);
  for (int k = 0; k < nz_; ++k) z_index_[free_[k]] = k;
  for (int k = 0; k < n_basic; ++k) basic_index_[basic_[k]] = k;
  A0N_.setZero(nb_, nz_);
  Zb_.setZero(nb_, nz_);
  X_.setZero(n_basic, nz_);
  bt_.setZero(nb_);
  qb0_.setZero(nb_);
  yB0_.setZero(n_basic);
  return true;
}

bool ContactElimination::factor(const MatrixXd& A, const VectorXd& b) {
  if (A.cols() != n_ || A.rows() != basic_.size()) return false;
  // Legs: q̈_L = c − E q̈_b.
  Mt_ = A.topLeftCorner(nb_, nb_);
  bt_ = b.head(nb_);
  for (Leg& leg : legs_) {
    for (int a = 0; a < leg.rows; ++a)
      for (int k = 0; k < leg.rows; ++k) leg.AL(a, k) = A(leg.row + a, leg.dofs[k]);
    if (leg.rows == 3) {  // a point foot: fixed-size inverse (general triangular solves cost more)
      const Eigen::PartialPivLU<Eigen::Matrix3d> lu(leg.AL);
      if (!well_conditioned(lu)) return false;
      const Eigen::Matrix3d inv = lu.inverse();
      leg.E.noalias() = inv * A.block<3, 6>(leg.row, 0);
      leg.c.noalias() = inv * b.segment<3>(leg.row);
    } else {
      leg.lu.compute(leg.AL);
      if (!well_conditioned(leg.lu)) return false;
      leg.E.noalias() = leg.lu.solve(A.block(leg.row, 0, leg.rows, nb_));
      leg.c.noalias() = leg.lu.solve(b.segment(leg.row, leg.rows));
    }
    // Base rows: M̃ = A_0b − Σ A_0L E, b̃ = b_0 − Σ A_0L c.
    for (int k = 0; k < leg.rows; ++k) {
      const auto a0 = A.col(leg.dofs[k]).head(nb_);
      Mt_.noalias() -= a0 * leg.E.row(k);
      bt_.noalias() -= a0 * leg.c[k];
    }
  }
  base_lu_.compute(Mt_);
  if (!well_conditioned(base_lu_)) return false;
  for (int k = 0; k < nz_; ++k) A0N_.col(k) = A.col(free_[k]).head(nb_);
  const Eigen::Matrix<double, 6, 6> Mt_inv = base_lu_.inverse();
  qb0_.noalias() = Mt_inv * bt_;
  Zb_.noalias() = -Mt_inv.lazyProduct(A0N_);
  // y_B = y_B0 + X z.
  X_.topRows(nb_) = Zb_;
  yB0_.head(nb_) = qb0_;
  int r = nb_;
  for (const Leg& leg : legs_) {
    X_.middleRows(r, leg.rows).noalias() = -leg.E.lazyProduct(Zb_);  // inner dimension 6
    yB0_.segment(r, leg.rows) = leg.c;
    yB0_.segment(r, leg.rows).noalias() -= leg.E * qb0_;
    r += leg.rows;
  }
  return true;
}

void ContactElimination::to_reduced(const Eigen::Ref<const MatrixXd>& rows, Eigen::Ref<MatrixXd> rows_z,
                                    Eigen::Ref<VectorXd> offset) {
  const int r = static_cast<int>(rows.rows()), nB = static_cast<int>(basic_.size());
  if (RB_.rows() < r) RB_.resize(r, nB);
  auto RB = RB_.topRows(r);
  for (int a = 0; a < nB; ++a) RB.col(a) = rows.col(basic_[a]);
  for (int k = 0; k < nz_; ++k) rows_z.col(k) = rows.col(free_[k]);
  rows_z.noalias() += RB * X_;
  offset.noalias() += RB * yB0_;
}

void ContactElimination::expand(const VectorXd& z, VectorXd& y) const {
  y.resize(n_);
  for (int k = 0; k < nz_; ++k) y[free_[k]] = z[k];
  for (int a = 0; a < basic_.size(); ++a) y[basic_[a]] = yB0_[a] + X_.row(a).dot(z);
}

}  // namespace wbid
