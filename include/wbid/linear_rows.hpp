#pragma once
// LinearRows: rows that are affine in the decision variables of the control problem,
//   lower <= A_qdd q̈ + A_tau τ + A_f f <= upper.
// Tasks use lower == upper == b (a cost ‖A y − b‖²); constraints use bounds (±inf when absent).
// Blocks with zero columns are absent. Formulations map these rows to their own variables,
// so one task or constraint serves both the full (q̈, τ, f) and the reduced (q̈, f) problem.
#include "wbid/fwd.hpp"

namespace wbid {

struct LinearRows {
  MatrixXd A_qdd;  // rows x nv (or 0 columns)
  MatrixXd A_tau;  // rows x na (or 0 columns)
  MatrixXd A_f;    // rows x nf (or 0 columns)
  VectorXd lower, upper;

  int rows() const { return static_cast<int>(lower.size()); }
  bool has_qdd() const { return A_qdd.cols() > 0; }
  bool has_tau() const { return A_tau.cols() > 0; }
  bool has_f() const { return A_f.cols() > 0; }
  /// Target of a cost row (lower == upper).
  const VectorXd& b() const { return lower; }

  /// Sizes the blocks (0 columns for an absent block) and zeroes them; no allocation when the
  /// sizes are unchanged.
  void resize(int rows, int nqdd, int ntau, int nf);
  /// Sets lower = upper = b for cost rows.
  void set_target(const Eigen::Ref<const VectorXd>& b);
};

}  // namespace wbid
