#include "wbid/solvers/qp_solver.hpp"

#include <stdexcept>

#include "wbid/solvers/auto_solver.hpp"
#include "wbid/solvers/daqp_solver.hpp"
#include "wbid/solvers/eiquadprog_solver.hpp"
#include "wbid/solvers/proxqp_solver.hpp"

namespace wbid {

void QpProblem::resize(int n, int n_eq, int n_in) {
  H.setZero(n, n);
  g.setZero(n);
  A.setZero(n_eq, n);
  b.setZero(n_eq);
  C.setZero(n_in, n);
  l.setConstant(n_in, -kInfinity);
  u.setConstant(n_in, kInfinity);
}

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "solved";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::MaxIterations: return "max_iterations";
    default: return "numerical_error";
  }
}

std::unique_ptr<QpSolver> make_solver(const std::string& name) {
  if (name == "eiquadprog") return std::make_unique<EiquadprogSolver>();
  if (name == "proxqp") return std::make_unique<ProxQpSolver>();
#ifdef WBID_HAVE_DAQP
  if (name == "daqp") return std::make_unique<DaqpSolver>();
  if (name == "auto") return std::make_unique<AutoSolver>();
#endif
  std::string names;
  for (const auto& n : available_solvers()) names += " '" + n + "'";
  throw std::invalid_argument("wbid: unknown QP solver '" + name + "'; available:" + names);
}

std::string default_solver() {
#ifdef WBID_HAVE_DAQP
  return "auto";
#else
  return "eiquadprog";
#endif
}

std::vector<std::string> available_solvers() {
#ifdef WBID_HAVE_DAQP
  return {"eiquadprog", "proxqp", "daqp", "auto"};
#else
  return {"eiquadprog", "proxqp"};
#endif
}

}  // namespace wbid
