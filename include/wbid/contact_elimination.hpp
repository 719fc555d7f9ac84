#pragma once
// ContactElimination: solves the equality constraints of the reduced formulation before the QP
// solver sees them, with the structure of legged robots. The base rows (Newton–Euler) and each
// rigid contact's rows J_b q̈_b + J_L q̈_L = r involve the base and that contact's own leg only,
// with J_L square (a 3-joint leg for a point foot, a 6-joint leg for a sole). So
//   q̈_L = J_L⁻¹ (r − J_b q̈_b)           (one small LU per leg)
//   q̈_b = M̃⁻¹ (b̃ − A_N z)                (one 6x6 LU, M̃ = M_bb − Σ M_bL J_L⁻¹ J_b)
// give y = y0 + Z z over the free variables z = (the other joints' q̈, the contact forces f),
// and the solver gets a QP in z with the same inequality rows and no equality. The solution is
// that of the original QP; `reduce` declines (the caller solves the original QP) when a leg or
// the base block is near singular.
#include <Eigen/LU>
#include <vector>

#include "wbid/contacts/contact.hpp"
#include "wbid/solvers/qp_problem.hpp"

namespace wbid {

class ContactElimination {
 public:
  /// Sets up the index sets; returns false when the problem lacks the structure (fixed base,
  /// compliant contacts, legs that share joints or do not match their contact's rows).
  bool setup(const RobotModel& robot, const ContactSet& contacts);
  /// Builds the QP in z from the reduced formulation's QP in y.
  bool reduce(const QpProblem& qp, QpProblem& reduced);
  /// y from the reduced solution; same inequality active set; objective of the original QP.
  void expand(const QpProblem& qp, const QpResult& reduced, QpResult& result) const;

 private:
  struct Leg {
    int row = 0, rows = 0;
    Eigen::VectorXi dofs;
    MatrixXd AL, E;  // rows x rows, rows x 6
    VectorXd c;
    Eigen::PartialPivLU<MatrixXd> lu;
  };
  int n_ = 0, nb_ = 0, nz_ = 0;
  std::vector<Leg> legs_;
  Eigen::VectorXi basic_, free_;  // indices in y
  Eigen::PartialPivLU<MatrixXd> base_lu_;
  MatrixXd Mt_, A0N_, Zb_, X_, HBB_, HBN_, HNN_, HX_;
  VectorXd bt_, qb0_, yB0_, gB_, gN_, cb_;
};

}  // namespace wbid
