#include "wbid/solvers/qp_solver.hpp"

#include <stdexcept>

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
#endif
  std::string names;
  for (const auto& n : available_solvers()) names += " '" + n + "'";
  throw std::invalid_argument("wbid: unknown QP solver '" + name + "'; available:" + names);
}

// eiquadprog: measured the fastest on the reference problems once the QPs became small
// (benchmarks/compare_tsid.py: HyQ standing, crawl and Talos, median and p99).
std::string default_solver() { return "eiquadprog"; }

std::vector<std::string> available_solvers() {
#ifdef WBID_HAVE_DAQP
  return {"eiquadprog", "proxqp", "daqp"};
#else
  return {"eiquadprog", "proxqp"};
#endif
}

}  // namespace wbid
