// The full (q̈, τ, f) and reduced (q̈, f) formulations solve the same problem.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "test_robots.hpp"
#include "wbid/wbid.hpp"

using namespace wbid;
using namespace wbid::test;

namespace {

struct Setup {
  Controller controller;
  std::shared_ptr<CoMTask> com;
  std::shared_ptr<PostureTask> posture;
  std::shared_ptr<FrameTask> trunk;
};

std::unique_ptr<Setup> make(const RobotModel& robot, FormulationType type, const std::string& solver,
                            int n_contacts, double force_regularization = 0.05, bool relaxation = true) {
  ControllerSettings settings;
  settings.force_regularization = force_regularization;
  settings.relaxation.enabled = relaxation;
  settings.formulation = type;
  settings.solver = solver;
  auto s = std::unique_ptr<Setup>(new Setup{Controller(robot, settings), nullptr, nullptr, nullptr});
  s->com = std::make_shared<CoMTask>("com", 1.0);
  s->com->set_kp(100.0);
  s->com->set_kd(20.0);
  s->posture = std::make_shared<PostureTask>(robot, "posture", 1e-2);
  s->posture->set_kp(10.0);
  s->posture->set_kd(6.0);
  s->trunk = std::make_shared<FrameTask>(robot, "trunk", "trunk", 0.5, FrameTaskType::Orientation);
  s->trunk->set_kp(100.0);
  s->trunk->set_kd(20.0);
  s->controller.add_task(s->com);
  s->controller.add_task(s->posture);
  s->controller.add_task(s->trunk);
  s->controller.add_task(std::make_shared<TorqueTask>(robot.na(), "torque", 1e-5));
  for (int i = 0; i < n_contacts; ++i) s->controller.add_contact(std::make_shared<PointContact>(robot, kHyqFeet[i]));
  return s;
}
}  // namespace

TEST(Formulations, FullEqualsReducedOnRandomStates) {
  const RobotModel robot = hyq();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VectorXd q0 = robot.reference_configuration("standing");
  int solved = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int n_contacts = 2 + trial % 3;  // 2, 3 or 4 feet on the ground
    auto full = make(robot, FormulationType::Full, "eiquadprog", n_contacts);
    auto reduced = make(robot, FormulationType::Reduced, "eiquadprog", n_contacts);
    VectorXd q = q0, v(robot.nv());
    for (int i = 7; i < robot.nq(); ++i) q[i] += 0.2 * u(rng);
    const Eigen::Quaterniond quat(Eigen::AngleAxisd(0.1 * u(rng), Vector3d(u(rng), u(rng), 1).normalized()));
    q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    for (int i = 0; i < robot.nv(); ++i) v[i] = 0.5 * u(rng);
    const Vector3d c_des(0.05 * u(rng), 0.05 * u(rng), 0.55 + 0.05 * u(rng));
    for (auto* s : {full.get(), reduced.get()}) {
      s->com->set_reference(c_des);
      s->posture->set_reference_from_configuration(q0);
      s->trunk->set_reference(Vector3d::Zero(), Matrix3d::Identity());
    }
    const Solution& a = full->controller.step(q, v);
    const Solution& b = reduced->controller.step(q, v);
    ASSERT_EQ(a.status, b.status) << "trial " << trial << ": " << a.message << " / " << b.message;
    if (!a.ok()) continue;
    ++solved;
    auto rel = [](const VectorXd& x, const VectorXd& y) { return (x - y).norm() / (1.0 + y.norm()); };
    EXPECT_LT(rel(a.qdd, b.qdd), 1e-8) << "trial " << trial;
    EXPECT_LT(rel(a.tau, b.tau), 1e-8) << "trial " << trial;
    EXPECT_LT(rel(a.f, b.f), 1e-8) << "trial " << trial;
  }
  EXPECT_GE(solved, 90);
}

TEST(Formulations, BackendsAgreeOnHyqStanding) {
  const RobotModel robot = hyq();
  const VectorXd q = robot.reference_configuration("standing");
  const VectorXd v = VectorXd::Zero(robot.nv());
  for (auto type : {FormulationType::Full, FormulationType::Reduced}) {
    auto a = make(robot, type, "eiquadprog", 4, 1e-5);
    auto b = make(robot, type, "auto", 4, 1e-5);
    auto c = make(robot, type, "daqp", 4, 1e-5);
    for (auto* s : {a.get(), b.get(), c.get()}) {
      s->com->set_reference(Vector3d(0.02, -0.01, 0.6));
      s->posture->set_reference_from_configuration(q);
      s->trunk->set_reference(Vector3d::Zero(), Matrix3d::Identity());
    }
    const Solution& sa = a->controller.step(q, v);
    const Solution& sb = b->controller.step(q, v);
    const Solution& sc = c->controller.step(q, v);
    ASSERT_TRUE(sa.ok()) << sa.message;
    ASSERT_TRUE(sb.ok()) << sb.message;
    ASSERT_TRUE(sc.ok()) << sc.message;
    EXPECT_LT((sa.tau - sb.tau).norm() / (1 + sa.tau.norm()), 1e-8);
    EXPECT_LT((sa.f - sb.f).norm() / (1 + sa.f.norm()), 1e-8);
    EXPECT_LT((sa.tau - sc.tau).norm() / (1 + sa.tau.norm()), 1e-8);
    EXPECT_LT((sa.f - sc.f).norm() / (1 + sa.f.norm()), 1e-8);
  }
}

TEST(Formulations, InfeasibleQpReturnsStatusAndZeros) {
  const RobotModel robot = hyq();
  for (const char* solver : {"eiquadprog", "daqp", "auto"}) {
    auto s = make(robot, FormulationType::Reduced, solver, 4, 0.05, /*relaxation=*/false);
    const VectorXd q = robot.reference_configuration("standing");
    s->com->set_reference(Vector3d(0, 0, 0.6));
    s->posture->set_reference_from_configuration(q);
    ASSERT_TRUE(s->controller.step(q, VectorXd::Zero(robot.nv())).ok());
    // 100 kN per foot cannot be produced with |τ| <= 150 N m.
    for (const char* foot : kHyqFeet) s->controller.contact(foot)->set_normal_force_bounds(1e5, kInfinity);
    const Solution& bad = s->controller.step(q, VectorXd::Zero(robot.nv()));
    EXPECT_EQ(bad.status, SolveStatus::Infeasible) << bad.message;
    EXPECT_FALSE(bad.message.empty());
    EXPECT_EQ(bad.tau.size(), 12);
    EXPECT_TRUE(bad.tau.allFinite());
    EXPECT_EQ(bad.tau.norm(), 0.0);
    EXPECT_TRUE(s->controller.active_constraints().empty());
  }
}

TEST(Formulations, InfeasibleQpIsRelaxedWithinTheTorqueLimits) {
  const RobotModel robot = hyq();
  for (const char* solver : {"eiquadprog", "daqp", "auto"}) {
    auto s = make(robot, FormulationType::Reduced, solver, 4);
    const VectorXd q = robot.reference_configuration("standing");
    for (const char* foot : kHyqFeet) s->controller.contact(foot)->set_normal_force_bounds(1e5, kInfinity);
    const Solution& sol = s->controller.step(q, VectorXd::Zero(robot.nv()));
    ASSERT_EQ(sol.status, SolveStatus::Relaxed) << sol.message;
    EXPECT_TRUE(sol.has_command());
    EXPECT_FALSE(sol.ok());
    EXPECT_NE(sol.message.find("infeasible"), std::string::npos) << sol.message;
    EXPECT_LE(sol.tau.cwiseAbs().maxCoeff(), robot.effort_limit().maxCoeff() + 1e-6);
    for (int i = 0; i < 4; ++i) EXPECT_GE(sol.f[3 * i + 2], 1e5 - 1e-3);  // the cones hold
    // The dynamics hold: M q̈ + h = Sᵀ τ + J_fᵀ f.
    const RobotState& st = s->controller.state();
    VectorXd gen = st.M() * sol.qdd + st.h();
    gen.tail(12) -= sol.tau;
    for (int i = 0; i < 4; ++i)
      gen -= s->controller.contacts()[i].force_jacobian().transpose() * sol.f.segment<3>(3 * i);
    EXPECT_LE(gen.cwiseAbs().maxCoeff(), 1e-6 * (1 + 1e5));
  }
}

TEST(Formulations, ConflictingJointLimitsAreNamed) {
  const RobotModel robot = hyq();
  JointLimitSettings limits;
  limits.acceleration = limits.velocity = true;
  auto s = make(robot, FormulationType::Reduced, "eiquadprog", 4, 0.05, /*relaxation=*/false);
  s->controller.joint_limits().set_settings(limits);
  s->controller.joint_limits().set_acceleration_limit(VectorXd::Constant(12, 1.0));
  const VectorXd q = robot.reference_configuration("standing");
  VectorXd v = VectorXd::Zero(robot.nv());
  v[6 + 3] = robot.velocity_limit()[3] + 1.0;  // 1 rad/s over the limit: needs q̈ <= −100
  const Solution& bad = s->controller.step(q, v);
  EXPECT_EQ(bad.status, SolveStatus::Infeasible);
  EXPECT_NE(bad.message.find(robot.actuated_joint_names()[3]), std::string::npos) << bad.message;
  EXPECT_EQ(bad.tau.norm(), 0.0);
}
