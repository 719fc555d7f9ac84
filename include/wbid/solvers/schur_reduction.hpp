#pragma once
// SchurReduction: removes from a QP without equalities the variables that appear in no
// inequality row (e.g. a humanoid's upper-body accelerations once the torque limits are
// screened out). Splitting y = (y_c, y_u), the cost's minimum over y_u for a given y_c is at
//   y_u = −H_uu⁻¹ (H_uc y_c + g_u),
// which leaves the QP  min ½ y_cᵀ (H_cc − H_cu H_uu⁻¹ H_uc) y_c + (g_c − H_cu H_uu⁻¹ g_u)ᵀ y_c
// s.t. l <= C_c y_c <= u: the same solution, and the active-set solver factors an n_c x n_c
// matrix instead of an n x n one.
#include <Eigen/Cholesky>

#include "wbid/solvers/qp_problem.hpp"

namespace wbid {

class SchurReduction {
 public:
  /// Fewer free variables are left in the QP: the reduction then costs more than it saves
  /// (callgrind, DAQP: +2k instructions per step for a quadruped's 3 swing-leg accelerations;
  /// −95k for Talos' 20 upper-body ones).
  static constexpr int kMinFreeVariables = 6;
  /// Forms the reduced QP of `qp` when it has no equality and some variables in no inequality
  /// row; false otherwise (or when H_uu is not positive definite): solve `qp` itself then.
  bool reduce(const QpProblem& qp);
  const QpProblem& reduced() const { return reduced_; }
  /// The solution of the original QP from the reduced QP's.
  void expand(const QpResult& reduced, QpResult& full);

 private:
  Eigen::VectorXi constrained_, free_;  // indices in y
  VectorXd column_max_, w_;
  Eigen::LLT<MatrixXd> llt_;  // H_uu = L Lᵀ
  MatrixXd Huu_, V_;          // V = L⁻¹ [H_uc, g_u]
  QpProblem reduced_;
  const QpProblem* qp_ = nullptr;
};

}  // namespace wbid
