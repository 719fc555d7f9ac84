#pragma once
// Relaxation: the problem solved when the hard one has no solution (e.g. after a push, when the
// torque limits cannot hold the feet still). It always has one: the dynamics, the torque limits
// and the friction cones stay hard (zero contact forces satisfy the cones and any torque within
// its limits gives an acceleration), and what can give is paid for, in this order:
//  1. joint limits and user constraints: a slack s on each row, l <= C y + s <= u, cost w_j ‖s‖²
//     (bounds that conflict, l > u, become the range between them);
//  2. the contacts' motion rows: J q̈ + J̇ q̇ = 0 (rhs) becomes the cost w_c ‖J q̈ − rhs‖², i.e. the
//     feet may accelerate (slip or lift) — heavier than 1, so they give last.
// Both weights are large compared with the tasks' (≈ 1 on m/s²), so the tasks give before them.
#include <vector>

#include "wbid/formulation.hpp"
#include "wbid/solvers/qp_problem.hpp"

namespace wbid {

struct RelaxationSettings {
  /// Solve the relaxed problem when the hard one fails (else: status Infeasible, zero outputs).
  bool enabled = true;
  /// Weight of the slack on joint-limit and user-constraint rows (rad/s², or the rows' units).
  double constraint_weight = 1e4;
  /// Weight of the contact acceleration residual (m/s², rad/s²).
  double contact_weight = 1e6;
  /// Damping mode, when even the relaxed problem fails: τ = −damping q̇ (N m s/rad per joint),
  /// within the torque limits.
  double damping = 1.0;
};

class Relaxation {
 public:
  /// `qp`: a formulation's QP in y (not in z), whose first `hard_eq` equality rows (the dynamics)
  /// stay hard and whose other equality rows (the contacts) become costs; the inequality rows of
  /// `blocks` that belong to a constraint other than `keep` (the torque limits) get slacks.
  void relax(const QpProblem& qp, int hard_eq, const std::vector<RowBlock>& blocks,
             const Constraint* keep, const RelaxationSettings& settings);
  const QpProblem& problem() const { return relaxed_; }
  /// Variables of the hard problem (the relaxed one adds one slack per soft row after them).
  int num_variables() const { return n_; }
  int num_slacks() const { return static_cast<int>(soft_rows_.size()); }
  /// Largest |J q̈ − rhs| of the contact rows and largest |slack| at a relaxed solution.
  double contact_residual(const VectorXd& y_relaxed) const;
  double max_slack(const VectorXd& y_relaxed) const;

 private:
  int n_ = 0;
  MatrixXd contact_A_;
  VectorXd contact_b_, residual_;
  std::vector<int> soft_rows_;
  QpProblem relaxed_;
};

}  // namespace wbid
