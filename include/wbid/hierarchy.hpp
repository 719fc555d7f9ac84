#pragma once
// Strict priorities: levels of tasks solved as a cascade of QPs (lexicographic optimality).
//
// The hard constraints A x = b, l <= C x <= u hold at every level. Level k minimises
//   ‖E_k x − e_k‖² + Σ_i w_i s_i²,   s = D_k x − clamp(D_k x, lower, upper)  (the violation)
// over the solutions that keep every level above at its optimum. The residual E_j x − e_j of
// a level being unique at its optimum (the cost is strictly convex in it), "at its optimum"
// is E_j x = E_j x_j*: the cascade parametrises x = x0 + N u with N a basis of the null space
// of the hard equalities and of the equality rows above (no growing stack of equalities), and
// keeps the inequality rows above with their optimal violations as bounds,
//   lower + s_j* <= D_j x <= upper + s_j*.
// A level is never infeasible (its violation gives); only the hard constraints can be. Each
// level's problem is solved exactly by a primal active set warm-started from the last tick's
// working set (src/least_squares_active_set.hpp); the backend's QP with a proximal term is its
// fallback (src/hierarchy_proximal.cpp).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "wbid/solvers/qp_solver.hpp"

namespace wbid {

namespace detail {
class LeastSquaresActiveSet;
}

/// One priority level's rows in the QP's variables x.
struct HierarchyLevel {
  int priority = 0;
  MatrixXd E;  // equality rows (the tasks' √weight folded in)
  VectorXd e;
  MatrixXd D;  // inequality rows
  VectorXd lower, upper, slack_weight;
  int eq_rows() const { return static_cast<int>(e.size()); }
  int in_rows() const { return static_cast<int>(lower.size()); }
  /// Sizes (no allocation when unchanged) and zeroes; bounds ±inf, slack weights 1.
  void resize(int eq_rows, int in_rows, int n);
};

/// What a level achieved (Solution::levels).
struct LevelReport {
  int priority = 0;
  /// ‖E x − e‖: the norm of the level's weighted equality rows (√ of their cost).
  double residual = 0;
  /// √(Σ w_i s_i²): the weighted violation of its inequality rows.
  double violation = 0;
  /// Inequality rows active in its QP: the hard ones, the levels above and its own.
  int active_rows = 0;
  int iterations = 0;
  /// Wall time of the level (µs).
  double time = 0;
  /// Its QP was solved (false: the level kept the solution of the levels above; see message).
  bool solved = false;
};

class HierarchySolver {
 public:
  /// `solver`: a backend name of available_solvers(); one instance per level (warm starts).
  explicit HierarchySolver(std::string solver = default_solver());

  /// Solves levels[0 .. count) in order over the hard constraints of `hard` (its H and g are
  /// ignored). Returns the status of the hard constraints: not Solved when level 0's QP fails
  /// (then x is zero). A later level that fails keeps the levels above's solution.
  QpStatus solve(const QpProblem& hard, const std::vector<HierarchyLevel>& levels, int count, VectorXd& x,
                 std::vector<LevelReport>& reports);

  /// (The fallback's) weight of the proximal term λ/2 ‖Zᵀ(u − u_j)‖² that makes a level's Hessian definite
  /// in the directions Z its equality rows leave flat, relative to the level's largest curvature
  /// (u: the step from the levels above's solution; u_j: the last proximal iterate).
  static constexpr double kProximal = 1e-4;
  /// Proximal iterations per level at most, and their stop: a step below this (relative to u).
  static constexpr int kMaxProximalSteps = 20;
  static constexpr double kProximalTolerance = 1e-11;
  /// When a proximal step shrinks by less than 0.3, the term is weakened 10× (down to this,
  /// relative to the level's largest curvature): a weakly curved direction converges then.
  static constexpr double kMinProximal = 1e-10;
  /// Relative threshold of the rank decisions (null spaces): a level's directions weaker than
  /// this (in singular value, relative to its strongest) count as flat, and stay free below.
  static constexpr double kRankThreshold = 1e-7;

  /// 0 (default): the levels below keep each level's equality rows at their optimal values t
  /// exactly (x stays in their null space). > 0: within |E x − t| <= tolerance (1 + |t|), as
  /// inequality rows, for every level but the last.
  void set_tolerance(double tolerance);
  double tolerance() const { return tolerance_; }

 private:
  // Everything whose size depends on the level: one per level, so that a tick like the last one
  // allocates nothing.
  struct Work {
    std::unique_ptr<QpSolver> solver;
    QpProblem qp;
    QpResult result;
    Eigen::ColPivHouseholderQR<MatrixXd> qr;
    MatrixXd En, Dn, CN, FN, Q, Et, N, NQ, CNQ, CNnext;  // N: the null-space basis after this level, CNnext: C N
    VectorXd er, hh, g0, center, flat_center, scratch, u, dx, values;
    int rank = 0;  // of En
    bool factored = false;  // En and qr are this tick's
    VectorXd sqrt_w, ey, y;  // the level's cost ‖E y − ey‖² over y = (u, s), its √(slack weights)
    std::shared_ptr<detail::LeastSquaresActiveSet> active_set;  // (shared: an incomplete type here)
  };
  bool setup_equalities(const QpProblem& hard);
  /// The QP of one level in y = (u, s), by the active set from the levels above's solution (the
  /// proximal iterations when it certifies no optimum); returns its status.
  QpStatus solve_level(Work& w, const QpProblem& hard, const HierarchyLevel& level, LevelReport& report, bool last);
  /// The level's least-squares step when its rows are independent, kept (true) if it binds no row.
  bool unconstrained_step(Work& w, const QpProblem& hard, const HierarchyLevel& level);
  /// En = E N and the QR of its transpose (the level's rank and flat directions), once per tick.
  void factor_level_rows(Work& w, const HierarchyLevel& level);
  /// The level's inequality rows over y: the hard ones, the levels above's, its own (w.qp's C, l, u).
  void build_rows(Work& w, const QpProblem& hard, const HierarchyLevel& level);
  /// At most `steps` proximal iterations of the level's QP (w.qp) with the backend; u in w.center.
  QpStatus proximal_solve(Work& w, const HierarchyLevel& level, LevelReport& report, int steps);
  /// Removes from N the directions of the level's equality rows (E N).
  void shrink_null_space(Work& w);
  void fix_equalities(const HierarchyLevel& level);
  /// Appends the level's inequality rows to the fixed ones, bounds shifted by their violation.
  void fix_inequalities(const HierarchyLevel& level);
  /// Σ w s² of the level's inequality rows at x0.
  double violation(const HierarchyLevel& level);

  std::string solver_name_;
  std::vector<Work> work_;
  Work eq_work_;  // the hard equalities' decomposition
  const MatrixXd* N_ = nullptr;   // the current basis (n x r_)
  const MatrixXd* CN_ = nullptr;  // the hard inequality rows in it (C N), when cn_valid_
  bool cn_valid_ = false;
  MatrixXd identity_;
  int n_ = 0, r_ = 0;
  VectorXd x0_, row_values_, slack_;
  MatrixXd F_;  // inequality rows of the levels above, with their bounds
  VectorXd F_lo_, F_hi_;
  int fixed_ = 0;
  double tolerance_ = 0.0;
};

}  // namespace wbid
