// Both QP backends against a closed-form KKT solution, and against each other.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "wbid/solvers/qp_solver.hpp"
#include "wbid/solvers/schur_reduction.hpp"

using namespace wbid;

namespace {
QpProblem random_qp(int n, int n_eq, int n_in, unsigned seed) {
  std::srand(seed);
  QpProblem qp;
  qp.resize(n, n_eq, n_in);
  const MatrixXd R = MatrixXd::Random(n, n);
  qp.H = R * R.transpose() + 0.1 * MatrixXd::Identity(n, n);
  qp.g = VectorXd::Random(n);
  qp.A = MatrixXd::Random(n_eq, n);
  qp.b = VectorXd::Random(n_eq);
  qp.C = MatrixXd::Random(n_in, n);
  qp.l = -VectorXd::Random(n_in).cwiseAbs() * 0.5;  // 0 is feasible for C y only if A allows it
  qp.u = VectorXd::Random(n_in).cwiseAbs() * 0.5;
  return qp;
}
}  // namespace

TEST(QpSolvers, EqualityConstrainedMatchesKkt) {
  for (const auto& name : available_solvers()) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      QpProblem qp = random_qp(12, 4, 0, seed);
      // KKT: [H Aᵀ; A 0] [y; λ] = [−g; b].
      MatrixXd K = MatrixXd::Zero(16, 16);
      K.topLeftCorner(12, 12) = qp.H;
      K.topRightCorner(12, 4) = qp.A.transpose();
      K.bottomLeftCorner(4, 12) = qp.A;
      VectorXd rhs(16);
      rhs << -qp.g, qp.b;
      const VectorXd y_ref = K.fullPivLu().solve(rhs).head(12);
      auto solver = make_solver(name);
      QpResult res;
      solver->solve(qp, res);
      ASSERT_EQ(res.status, QpStatus::Solved) << name;
      EXPECT_LT((res.y - y_ref).norm(), 1e-7 * (1 + y_ref.norm())) << name << " seed " << seed;
    }
  }
}

TEST(QpSolvers, BackendsAgreeWithInequalities) {
  for (const auto& name : available_solvers()) {
    auto reference = make_solver("eiquadprog");
    auto solver = make_solver(name);  // one instance: DAQP warm-starts across the seeds
    for (unsigned seed = 1; seed <= 20; ++seed) {
      QpProblem qp = random_qp(15, 3, 20, 100 + seed);
      qp.b.setZero();  // y = 0 is feasible (l < 0 < u)
      QpResult a, b;
      reference->solve(qp, a);
      solver->solve(qp, b);
      ASSERT_EQ(a.status, QpStatus::Solved);
      ASSERT_EQ(b.status, QpStatus::Solved) << name;
      EXPECT_LT((a.y - b.y).norm(), 1e-6 * (1 + a.y.norm())) << name << " seed " << seed;
      // Constraints hold, and an active row sits on its bound.
      const VectorXd c = qp.C * b.y;
      EXPECT_LT((qp.A * b.y - qp.b).cwiseAbs().maxCoeff(), 1e-9) << name;
      EXPECT_GE((c - qp.l).minCoeff(), -1e-9) << name;
      EXPECT_GE((qp.u - c).minCoeff(), -1e-9) << name;
      for (int i = 0; i < qp.n_in(); ++i) {
        if (b.active[i] > 0) EXPECT_NEAR(c[i], qp.u[i], 1e-9) << name;
        if (b.active[i] < 0) EXPECT_NEAR(c[i], qp.l[i], 1e-9) << name;
        EXPECT_EQ(a.active[i], b.active[i]) << name << " row " << i << " seed " << seed;
      }
    }
  }
}

TEST(QpSolvers, WarmStartedBackendsFollowSlackAndBindingQps) {
  // No equalities: DAQP checks the unconstrained optimum when its working set is empty (the last
  // solution had no active row). Alternate QPs whose optimum is inside the box and QPs where rows
  // bind, on one instance per backend: the solutions and active sets must be eiquadprog's.
  auto reference = make_solver("eiquadprog");
  for (const auto& name : available_solvers()) {
    auto solver = make_solver(name);
    int slack = 0, binding = 0;
    for (unsigned seed = 1; seed <= 24; ++seed) {
      QpProblem qp = random_qp(12, 0, 16, 500 + seed);
      qp.g *= seed % 3 == 0 ? 8.0 : 0.01;  // every third QP: the unconstrained optimum leaves the box
      QpResult a, b;
      reference->solve(qp, a);
      solver->solve(qp, b);
      ASSERT_EQ(a.status, QpStatus::Solved);
      ASSERT_EQ(b.status, QpStatus::Solved) << name << " seed " << seed;
      EXPECT_LT((a.y - b.y).norm(), 1e-6 * (1 + a.y.norm())) << name << " seed " << seed;
      EXPECT_EQ(a.active, b.active) << name << " seed " << seed;
      (a.active.any() ? binding : slack) += 1;
    }
    EXPECT_GE(slack, 8) << name;
    EXPECT_GE(binding, 4) << name;
  }
}

TEST(SchurReduction, SolvesTheOriginalQp) {
  // Variables 0, 3, 4, 8, 9, 11 in no inequality row: the reduced QP and the expansion must give the
  // original QP's solution and active set, with several rows active.
  auto solver = make_solver("eiquadprog");
  SchurReduction schur;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    QpProblem qp = random_qp(12, 0, 12, 300 + seed);
    for (int j : {0, 3, 4, 8, 9, 11}) qp.C.col(j).setZero();
    qp.g *= 5.0;  // push the unconstrained optimum out of the box
    QpResult direct, reduced, expanded;
    solver->solve(qp, direct);
    ASSERT_EQ(direct.status, QpStatus::Solved);
    ASSERT_TRUE(schur.reduce(qp));
    EXPECT_EQ(schur.reduced().n(), 6);
    solver->solve(schur.reduced(), reduced);
    schur.expand(reduced, expanded);
    ASSERT_EQ(expanded.status, QpStatus::Solved);
    EXPECT_LT((expanded.y - direct.y).norm(), 1e-9 * (1 + direct.y.norm())) << "seed " << seed;
    EXPECT_NEAR(expanded.objective, direct.objective, 1e-9 * (1 + std::abs(direct.objective)));
    EXPECT_EQ(expanded.active, direct.active) << "seed " << seed;
    EXPECT_GT(direct.active.cwiseAbs().sum(), 0) << "seed " << seed;
  }
  // Nothing to reduce: every variable constrained, equalities present, or too few free variables.
  EXPECT_FALSE(schur.reduce(random_qp(6, 0, 8, 1)));
  EXPECT_FALSE(schur.reduce(random_qp(6, 2, 8, 1)));
  QpProblem few = random_qp(10, 0, 12, 1);
  for (int j = 0; j < SchurReduction::kMinFreeVariables - 1; ++j) few.C.col(j).setZero();
  EXPECT_FALSE(schur.reduce(few));
}

TEST(QpSolvers, InfeasibleIsReported) {
  for (const auto& name : available_solvers()) {
    QpProblem qp;
    qp.resize(2, 0, 2);
    qp.H.setIdentity();
    qp.C << 1, 0, 1, 0;
    qp.l << 1, -kInfinity;
    qp.u << kInfinity, 0;  // y0 >= 1 and y0 <= 0
    QpResult res;
    make_solver(name)->solve(qp, res);
    EXPECT_NE(res.status, QpStatus::Solved) << name;
  }
}

TEST(QpSolvers, UnknownNameThrows) { EXPECT_THROW(make_solver("nope"), std::invalid_argument); }
