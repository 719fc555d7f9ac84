#pragma once
// Private to the controller's sources: the per-contact-set workspace and the helpers its solve
// paths share (the hard problem in controller.cpp, the relaxed one in controller_relaxed.cpp).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "wbid/contact_elimination.hpp"
#include "wbid/controller.hpp"
#include "wbid/solvers/schur_reduction.hpp"

namespace wbid {

struct Controller::Workspace {
  Workspace(FormulationType type, const std::string& solver_name)
      : formulation(type), solver(make_solver(solver_name)) {}
  // The problem this workspace serves: the active contacts (in order; held, so that a new contact
  // cannot take a freed one's address and its leg elimination), their inequality rows, the
  // enabled constraints.
  std::vector<std::shared_ptr<const Contact>> contacts;
  int nf = -1, contact_rows = -1;
  unsigned constraints_mask = 0;
  bool relaxed = false;  // serves the relaxed problem (no elimination)
  bool hierarchy = false;  // serves the hierarchical solve
  std::vector<HierarchyLevel> levels;
  std::unique_ptr<HierarchySolver> hierarchy_solver;
  Relaxation relaxation;
  Formulation formulation;
  std::unique_ptr<QpSolver> solver;
  QpProblem qp;
  QpResult result;
  Solution solution;
  VectorXd eq_residual, in_values;  // constraint check of the solution
  // The QP in the free variables z, when the structure allows (reduced formulation, legs).
  bool eliminate = false;
  ContactElimination elimination;
  QpResult z_result;
  std::unique_ptr<QpSolver> fallback;  // for the QP in y, on a tick when elimination declines
  // The variables in no inequality row, solved for in closed form before the solver.
  SchurReduction schur;
  QpResult schur_result;
  void solve(QpSolver& solver, const QpProblem& problem, QpResult& out) {
    if (!schur.reduce(problem)) return solver.solve(problem, out);
    solver.solve(schur.reduced(), schur_result);
    schur.expand(schur_result, out);
  }
};

namespace detail {
using Clock = std::chrono::steady_clock;
inline double micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
template <typename V>
double max_abs(const V& x) {
  return x.size() ? x.cwiseAbs().maxCoeff() : 0.0;
}
constexpr double kMaxQpEntry = 1e15;
/// "" when A y = b and l <= C x <= u hold to 1e-6 (relative to b and x), else what is violated.
inline std::string check_solution(const MatrixXd& A, const VectorXd& b, const VectorXd& y, const QpProblem& qp,
                           const VectorXd& x, VectorXd& eq_residual, VectorXd& in_values) {
  eq_residual.resize(b.size());
  in_values.resize(qp.n_in());
  eq_residual.noalias() = A * y;
  eq_residual -= b;
  in_values.noalias() = qp.C * x;
  const double eq_err = b.size() ? eq_residual.cwiseAbs().maxCoeff() : 0.0;
  const double in_err =
      qp.n_in() ? std::max((qp.l - in_values).maxCoeff(), (in_values - qp.u).maxCoeff()) : 0.0;
  // Relative to the problem's and the solution's magnitudes (rounding grows with them).
  const double scale = 1.0 + std::max(b.size() ? b.cwiseAbs().maxCoeff() : 0.0, max_abs(x));
  if (eq_err > 1e-6 * scale || in_err > 1e-6 * scale)
    return "QP solution violates its constraints (equality " + std::to_string(eq_err) + ", inequality " +
           std::to_string(in_err) + ")";
  return "";
}

// The regularisation tasks (acceleration, force, friction margin) stay last in tasks_.
constexpr int kRegularizationTasks = 3;
}  // namespace detail

}  // namespace wbid
