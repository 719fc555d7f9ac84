#include "wbid/contact_elimination.hpp"

#include <algorithm>
#include <cmath>

namespace wbid {

namespace {
/// Whether an LU's pivots are all significant (|u_min| / |u_max| > 1e-9): a cheap, allocation-free
/// stand-in for a condition estimate (Eigen's rcond() allocates).
template <typename LU>
bool well_conditioned(const LU& lu) {
  const auto d = lu.matrixLU().diagonal().cwiseAbs();
  return d.minCoeff() > 1e-9 * d.maxCoeff();
}

/// E = A_L⁻¹ A_b, c = A_L⁻¹ r for a leg of N rows (its rows of A start at `row`).
template <int N, typename Leg, typename LegE, typename LegC>
bool solve_leg(const Leg& AL, const MatrixXd& A, const VectorXd& b, int row, LegE& E, LegC& c) {
  Eigen::Matrix<double, N, N> inv;
  if constexpr (N == 3) {  // cofactors; |det| against Hadamard's bound Π ‖column‖
    const Eigen::Matrix3d L = AL;
    double det = 0.0;
    bool invertible = false;
    L.computeInverseAndDetWithCheck(inv, det, invertible, 0.0);
    if (!(std::abs(det) > 1e-9 * L.col(0).norm() * L.col(1).norm() * L.col(2).norm())) return false;
  } else {
    const Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> lu(AL);
    if (!well_conditioned(lu)) return false;
    inv = lu.inverse();
  }
  E.noalias() = inv * A.block<N, 6>(row, 0);
  c.noalias() = inv * b.segment<N>(row);
  return true;
}

/// S += Eᵀ diag(W_leg) E and l −= Eᵀ L_leg for a leg of N rows (at `row` in y_B).
template <int N, typename LegE>
void add_leg_basic_costs(const LegE& E_leg, const VectorXd& W, const VectorXd& L, int row,
                         Eigen::Matrix<double, 6, 6>& S, Vector6d& l) {
  const Eigen::Matrix<double, N, 6> E = E_leg.template topRows<N>();
  const Eigen::Matrix<double, N, 6> WE = W.segment<N>(row).asDiagonal() * E;
  S.noalias() += E.transpose() * WE;
  l.noalias() -= E.transpose() * L.segment<N>(row);
}

/// B ← M⁻¹ B for the 6x6 base block, by Gaussian elimination with partial pivoting on all the
/// right-hand sides at once (cheaper here than an LU and its triangular solves); false when a
/// pivot is below 1e-9 of M's largest entry.
bool solve_base_block(Eigen::Matrix<double, 6, 6> M, Eigen::Matrix<double, 6, Eigen::Dynamic>& B) {
  const double largest = M.cwiseAbs().maxCoeff();
  for (int c = 0; c < 6; ++c) {
    int p = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::abs(M(r, c)) > std::abs(M(p, c))) p = r;
    if (!(std::abs(M(p, c)) > 1e-9 * largest)) return false;
    if (p != c) {
      M.row(p).swap(M.row(c));
      B.row(p).swap(B.row(c));
    }
    for (int r = c + 1; r < 6; ++r) {
      const double l = M(r, c) / M(c, c);
      if (l == 0.0) continue;
      for (int k = c + 1; k < 6; ++k) M(r, k) -= l * M(c, k);
      B.row(r) -= l * B.row(c);
    }
  }
  for (int c = 5; c >= 0; --c) {
    B.row(c) /= M(c, c);
    for (int r = 0; r < c; ++r) B.row(r) -= M(r, c) * B.row(c);
  }
  return true;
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
    if (c.couples_force() || c.support().size() != c.motion_dim() ||
        (c.motion_dim() != 3 && c.motion_dim() != 6))
      return false;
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
  ZbB_.setZero(nb_, nz_ + 1);
  SZ_.setZero(nb_, nz_);
  Zb_.setZero(nb_, nz_);
  X_.setZero(n_basic, nz_);
  yB0_.setZero(n_basic);
  return true;
}

bool ContactElimination::factor(const MatrixXd& A, const VectorXd& b) {
  if (A.cols() != n_ || A.rows() != basic_.size()) return false;
  // Legs: q̈_L = c − E q̈_b. (The base block is 6x6: setup checked it; fixed sizes below.)
  Mt_ = A.topLeftCorner<6, 6>();
  Vector6d bt = b.head<6>();
  for (Leg& leg : legs_) {
    for (int a = 0; a < leg.rows; ++a)
      for (int k = 0; k < leg.rows; ++k) leg.AL(a, k) = A(leg.row + a, leg.dofs[k]);
    // A point foot (3) or a sole (6): fixed-size inverses (general triangular solves cost more).
    const bool solved = leg.rows == 3 ? solve_leg<3>(leg.AL, A, b, leg.row, leg.E, leg.c)
                                      : solve_leg<6>(leg.AL, A, b, leg.row, leg.E, leg.c);
    if (!solved) return false;
    // Base rows: M̃ = A_0b − Σ A_0L E, b̃ = b_0 − Σ A_0L c.
    for (int k = 0; k < leg.rows; ++k) {
      const auto a0 = A.col(leg.dofs[k]).head<6>();
      Mt_.noalias() -= a0 * leg.E.row(k);
      bt.noalias() -= a0 * leg.c[k];
    }
  }
  // [Z_b, q̈_b0] = M̃⁻¹ [−A_0N, b̃].
  for (int k = 0; k < nz_; ++k) ZbB_.col(k) = -A.col(free_[k]).head<6>();
  ZbB_.col(nz_) = bt;
  if (!solve_base_block(Mt_, ZbB_)) return false;
  Zb_ = ZbB_.leftCols(nz_);
  const Vector6d qb0 = ZbB_.col(nz_);
  // y_B = y_B0 + X z.
  X_.topRows<6>() = Zb_;
  yB0_.head<6>() = qb0;
  for (const Leg& leg : legs_) {
    if (leg.rows == 3) {
      const Eigen::Matrix<double, 3, 6> E = leg.E.topRows<3>();
      X_.middleRows<3>(leg.row).noalias() = -E.lazyProduct(Zb_);
      yB0_.segment<3>(leg.row) = leg.c.head<3>() - E * qb0;
    } else {
      X_.middleRows(leg.row, leg.rows).noalias() = -leg.E.lazyProduct(Zb_);  // inner dimension 6
      yB0_.segment(leg.row, leg.rows) = leg.c;
      yB0_.segment(leg.row, leg.rows).noalias() -= leg.E * qb0;
    }
  }
  return true;
}

void ContactElimination::add_basic_costs(const VectorXd& W, const VectorXd& L, MatrixXd& H,
                                         VectorXd& g) {
  // X = P Z_b with P = [I; −E_1; −E_2; ...]: Σ_b W_b (X_b z)² = zᵀ Z_bᵀ S Z_b z with the 6x6
  // S = Pᵀ W P, and the linear term is (Pᵀ L)ᵀ Z_b z — one 6x6 product instead of a Gram of n_B rows.
  Eigen::Matrix<double, 6, 6> S = W.head<6>().asDiagonal();
  Vector6d l = L.head<6>();
  for (const Leg& leg : legs_) {
    if (leg.rows == 3)
      add_leg_basic_costs<3>(leg.E, W, L, leg.row, S, l);
    else
      add_leg_basic_costs<6>(leg.E, W, L, leg.row, S, l);
  }
  SZ_.noalias() = S.lazyProduct(Zb_);
  H.topLeftCorner(nz_, nz_).triangularView<Eigen::Lower>() += Zb_.transpose().lazyProduct(SZ_);
  g.head(nz_).noalias() += Zb_.transpose() * l;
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
