#pragma once
// ContactElimination: solves the equality constraints of the reduced formulation before the QP
// solver sees them, with the structure of legged robots. The base rows (Newton–Euler) and each
// rigid contact's rows J_b q̈_b + J_L q̈_L = r involve the base and that contact's own leg only,
// with J_L square (a 3-joint leg for a point foot, a 6-joint leg for a sole). So
//   q̈_L = J_L⁻¹ (r − J_b q̈_b)           (a 3x3 or 6x6 inverse per leg)
//   q̈_b = M̃⁻¹ (b̃ − A_N z)                (one 6x6 elimination, M̃ = M_bb − Σ M_bL J_L⁻¹ J_b)
// give the basic variables y_B = y_B0 + X z in terms of the free ones z = (the other joints' q̈,
// the contact forces f), and the formulation builds its costs and inequalities directly in z:
// a smaller QP with no equality, whose solution is that of the original one.
#include <Eigen/LU>
#include <vector>

#include "wbid/contacts/contact.hpp"

namespace wbid {

class ContactElimination {
 public:
  /// Sets up the index sets; returns false when the problem lacks the structure (fixed base,
  /// compliant contacts, legs that share joints or do not match their contact's 3 or 6 rows).
  bool setup(const RobotModel& robot, const ContactSet& contacts);
  /// Solves the equalities A y = b (base rows, then the contacts' rows) for y_B = y_B0 + X z.
  /// Returns false when a leg or the base block is near singular.
  bool factor(const MatrixXd& A, const VectorXd& b);

  int nz() const { return nz_; }
  /// Index in z of the variable y_j, or −1 if it is basic.
  int z_index(int j) const { return z_index_[j]; }
  /// Row of X of the basic variable y_j, or −1 if it is free.
  int basic_index(int j) const { return basic_index_[j]; }
  int num_basic() const { return static_cast<int>(basic_.size()); }
  const VectorXd& yB0() const { return yB0_; }
  /// Rows R y (r x n) as R_z z + offset: R_z = R_N + R_B X, offset += R_B y_B0.
  void to_reduced(const Eigen::Ref<const MatrixXd>& rows, Eigen::Ref<MatrixXd> rows_z,
                  Eigen::Ref<VectorXd> offset);
  /// Adds W_b and L_b of the basic variables b to the QP: H += Σ_b W_b X_bᵀ X_b (lower triangle),
  /// g += Σ_b L_b X_bᵀ — unit-row costs on basic variables, through the base acceleration's map.
  void add_basic_costs(const VectorXd& W, const VectorXd& L, MatrixXd& H, VectorXd& g);
  /// y from z.
  void expand(const VectorXd& z, VectorXd& y) const;

 private:
  // A leg's blocks have at most 6 rows (a sole): sized at run time, stored on the stack.
  using LegMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using LegMatrix6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 6, 6>;
  using LegVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  struct Leg {
    int row = 0, rows = 0;
    Eigen::VectorXi dofs;
    LegMatrix AL;  // rows x rows
    LegMatrix6 E;  // rows x 6
    LegVector c;
  };
  int n_ = 0, nb_ = 0, nz_ = 0;
  std::vector<Leg> legs_;
  Eigen::VectorXi basic_, free_, z_index_, basic_index_;  // basic_ / free_: indices in y
  Eigen::Matrix<double, 6, 6> Mt_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> ZbB_, Zb_;  // base rows: 6 x (nz + 1), 6 x nz
  MatrixXd X_, RB_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> SZ_;  // S Z_b of add_basic_costs
  VectorXd yB0_;
};

}  // namespace wbid
