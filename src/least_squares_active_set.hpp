#pragma once
// One hierarchy level's QP, exactly, by a primal active-set method:
//   min ‖E y − e‖²   s.t.   lo <= G y <= hi,
// from a feasible y. E may leave directions flat (a level's tasks rarely fix every variable): each
// step is the minimum-norm one towards the minimum on the current face, so flat directions never
// need a regularisation (the proximal iterations a dual solver needs: ill-conditioned and slow
// when many rows bind). Warm start: the rows active at the start form the first working set — the
// level above's optimum, which mostly shares this level's binding limits.
#include <Eigen/Core>

#include "least_squares_cost.hpp"
#include "pivoted_qr.hpp"

namespace wbid::detail {

class LeastSquaresActiveSet {
 public:
  /// y: a feasible point on entry, the minimiser on success (true). False: no certified optimum
  /// within `max_iterations` (cycling on degenerate rows, or a start outside the bounds); y is
  /// then feasible but not optimal.
  bool solve(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
             const Eigen::Ref<const MatrixXd>& G, const Eigen::Ref<const VectorXd>& lo,
             const Eigen::Ref<const VectorXd>& hi, Eigen::Ref<VectorXd> y, int max_iterations);
  /// The working set of the last solve (the previous tick's, for the same rows) as a guess: its
  /// face's minimum, kept (true, in y) when it is feasible and its multipliers certify it. One
  /// factorisation: the common tick, whose binding rows are the last tick's.
  bool solve_from_last(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                       const Eigen::Ref<const MatrixXd>& G, const Eigen::Ref<const VectorXd>& lo,
                       const Eigen::Ref<const VectorXd>& hi, Eigen::Ref<VectorXd> y);
  int iterations() const { return iterations_; }
  /// The cost rows the caller sets before a solve (kept here: their scratch is sized once).
  LeastSquaresCost& cost() { return cost_; }
  /// Rows in the final working set.
  int active_rows() const { return count_; }

  /// Rank decisions (relative to the largest pivot), as the cascade's null spaces.
  static constexpr double kRankThreshold = 1e-9;
  /// Updates of the last working set (a row in or out each) before the caller falls back.
  static constexpr int kGuessUpdates = 3;

 private:
  void size(int n, int rows, int me);
  /// A row into the working set, at its upper (+1) or lower (−1) bound, the factors updated;
  /// false when they need a new factorisation.
  bool join(const Eigen::Ref<const MatrixXd>& G, int row, int side);
  /// The working set's j-th row out, the factors updated; false when they need a new one.
  bool leave(const Eigen::Ref<const MatrixXd>& G, int j);
  void factor_working_set(const Eigen::Ref<const MatrixXd>& G);
  /// The minimum-norm step p to the minimum of ‖E (y + p) − e‖ over the face (G_W p = 0).
  void face_step(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                 const Eigen::Ref<const VectorXd>& y);
  bool pulls_wrong(double nu, int row, const Eigen::Ref<const VectorXd>& lo, const Eigen::Ref<const VectorXd>& hi) const;
  /// The working row whose multiplier has the wrong sign the most (−1: none, y is optimal); the
  /// multipliers in grad_'s head, in the working rows' order.
  int worst_multiplier(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                       const Eigen::Ref<const VectorXd>& y, const Eigen::Ref<const VectorXd>& lo,
                       const Eigen::Ref<const VectorXd>& hi);

  Eigen::VectorXi side_;     // per row: +1 at its upper bound, −1 at its lower one, 0 free
  Eigen::VectorXi working_;  // the working rows, in the order of face_'s columns
  Eigen::VectorXi order_;
  int count_ = 0, iterations_ = 0;
  double multiplier_scale_ = 0;
  int last_n_ = -1, last_rows_ = -1, last_me_ = -1;  // the shape of the last solve
  PivotedQr face_;  // G_Wᵀ = Q R Pᵀ: Z = Q's last n − rank columns span the face
  PivotedQr step_;  // (E Z)ᵀ
  PivotedQr over_;  // R₁ᵀ of step_ when E Z has dependent rows (least squares)
  LeastSquaresCost cost_;
  MatrixXd Z_, EZ_;
  VectorXd p_, r_, c_, t_, grad_, v_, row_norm_;
};

}  // namespace wbid::detail
