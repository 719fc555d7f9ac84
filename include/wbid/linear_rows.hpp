#pragma once
// LinearRows: rows that are affine in the decision variables of the control problem,
//   lower <= A_qdd q̈ + A_tau τ + A_f f <= upper.
// Tasks use lower == upper == b (a cost ‖A y − b‖²); constraints use bounds (±inf when absent).
// Blocks with zero columns are absent. Formulations map these rows to their own variables,
// so one task or constraint serves both the full (q̈, τ, f) and the reduced (q̈, f) problem.
#include <string>

#include "wbid/fwd.hpp"

namespace wbid {

struct LinearRows {
  /// Unit rows: row i is the variable `selection[i]` of one block (−1: an empty row). The
  /// formulation then adds them to the QP's diagonal instead of forming dense products.
  enum class Selection { None, Qdd, Tau, F };

  MatrixXd A_qdd;  // rows x nv (or 0 columns)
  MatrixXd A_tau;  // rows x na (or 0 columns)
  MatrixXd A_f;    // rows x nf (or 0 columns)
  VectorXd lower, upper;
  Selection selection_block = Selection::None;
  Eigen::VectorXi selection;
  /// Cost rows only: the task's weight is multiplied by it, so a task can state its rows in its
  /// own units (forces per robot weight: ForceRegularization). Reset to 1 by resize.
  double weight_scale = 1.0;

  int rows() const { return static_cast<int>(lower.size()); }
  /// Target of a cost row (lower == upper).
  const VectorXd& b() const { return lower; }

  /// Sizes the blocks (0 columns for an absent block) and zeroes them; no allocation when the
  /// sizes are unchanged.
  void resize(int rows, int nqdd, int ntau, int nf);
  /// Makes the rows unit rows of a block (no dense blocks), bounds ±inf.
  void resize_selection(int rows, Selection block);
  bool is_selection() const { return selection_block != Selection::None; }
  /// Sets lower = upper = b for cost rows.
  void set_target(const Eigen::Ref<const VectorXd>& b);
  /// Throws std::logic_error naming `owner` unless the blocks have 0 or (nv, na, nf) columns,
  /// as many rows as the bounds, and the unit rows select existing variables (or -1).
  void check_shape(const std::string& owner, int nv, int na, int nf) const;
  /// Largest violation of the bounds at (q̈, τ, f), relative to 1 + |bound| (<= 0: satisfied).
  double max_violation(const VectorXd& qdd, const VectorXd& tau, const VectorXd& f) const;
};

}  // namespace wbid
