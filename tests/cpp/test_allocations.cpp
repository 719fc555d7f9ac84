// The control step allocates no heap memory after warm-up, contact switches included.
// malloc is interposed in this executable (glibc: the real one is __libc_malloc); Eigen and
// operator new both go through it.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdlib>

#include "wbid/wbid.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

extern "C" void* malloc(size_t n) {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (std::getenv("WBID_ALLOC_TRAP")) raise(SIGTRAP);  // debug: where does it allocate?
  }
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t m) {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (std::getenv("WBID_ALLOC_TRAP")) raise(SIGTRAP);
  }
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, size_t n) {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (std::getenv("WBID_ALLOC_TRAP")) raise(SIGTRAP);
  }
  return __libc_realloc(p, n);
}

using namespace wbid;

namespace {
const std::string kRobots = WBID_ROBOTS_DIR;
const char* kFeet[] = {"lf_foot", "lh_foot", "rf_foot", "rh_foot"};

long count_allocations(const std::function<void()>& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

RobotModel load(const std::string& urdf, const std::string& srdf) {
  RobotModel robot = RobotModel::from_urdf(kRobots + urdf);
  robot.load_srdf(kRobots + srdf);
  return robot;
}

/// A controller with a CoM task (weight 1) and a posture task (weight 1e-2) held at the
/// reference configuration `ref`, its state updated there (q0, zero velocity).
struct CoMPostureController {
  CoMPostureController(const RobotModel& robot, const std::string& solver, double kp, double kd,
                       const std::string& ref, double hierarchy_tolerance = 0.0)
      : controller(robot, settings(solver, hierarchy_tolerance)),
        com(std::make_shared<CoMTask>("com", 1.0)),
        posture(std::make_shared<PostureTask>(robot, "posture", 1e-2)),
        q0(robot.reference_configuration(ref)),
        q(q0),
        v(VectorXd::Zero(robot.nv())) {
    com->set_kp(kp);
    com->set_kd(kd);
    controller.add_task(com);
    controller.add_task(posture);
    posture->set_reference_from_configuration(q0);
    controller.update(q, v);
    c0 = controller.state().com();
  }
  static ControllerSettings settings(const std::string& solver, double hierarchy_tolerance) {
    ControllerSettings s;
    s.solver = solver;
    s.hierarchy_tolerance = hierarchy_tolerance;
    s.friction_margin = 1.0;  // as the walking controller: its task allocates nothing either
    return s;
  }
  Controller controller;
  std::shared_ptr<CoMTask> com;
  std::shared_ptr<PostureTask> posture;
  const VectorXd q0;
  VectorXd q, v;
  Vector3d c0;
};

/// Torque limits at 0.8 of the largest torque of the controller's last solution (they bind) and
/// back to the efforts; the vectors are made here, outside the counted steps.
struct BindingLimits {
  explicit BindingLimits(Controller& c)
      : controller(c),
        effort(c.torque_limits().tau_max()),
        minus_effort(-effort),
        tight(0.8 * c.solution().tau.cwiseAbs().maxCoeff() * VectorXd::Ones(effort.size())),
        minus_tight(-tight) {}
  /// 20 steps with the limits binding (the screened QP rejected, the whole one solved), then 20
  /// with them released.
  template <typename Tick>
  void run(Tick& tick) {
    controller.torque_limits().set_limits(minus_tight, tight);
    for (int k = 0; k < 20; ++k) tick(k);
    controller.torque_limits().set_limits(minus_effort, effort);
    for (int k = 0; k < 20; ++k) tick(k);
  }
  Controller& controller;
  const VectorXd effort, minus_effort, tight, minus_tight;
};
}  // namespace

TEST(AllocationCounter, InterposerCounts) {
  EXPECT_GE(count_allocations([] {
              VectorXd x(100);
              x.setOnes();
              EXPECT_EQ(x.sum(), 100.0);
            }),
            1);
}

class Allocations : public ::testing::TestWithParam<std::string> {};

/// HyQ's crawl switches, weighted or with four strict levels (CoM ≻ swing foot ≻ trunk ≻ posture).
void hyq_crawl_allocates_nothing(const std::string& solver, bool priorities, double tolerance = 0.0) {
  RobotModel robot = load("/hyq_description/robots/hyq_no_sensors.urdf", "/hyq_description/srdf/hyq.srdf");
  CoMPostureController setup(robot, solver, 100.0, 20.0, "standing", tolerance);
  Controller& controller = setup.controller;
  CoMTask& com = *setup.com;
  const VectorXd& q0 = setup.q0;
  VectorXd &q = setup.q, &v = setup.v;
  const Vector3d& c0 = setup.c0;
  controller.add_task(std::make_shared<FrameTask>(robot, "trunk", "trunk", 0.5, FrameTaskType::Orientation),
                      priorities ? 2 : 0);
  auto momentum = std::make_shared<MomentumTask>("momentum", 0.1);  // angular momentum damping
  momentum->set_kd(5.0);
  momentum->set_mask((VectorXd(6) << 0, 0, 0, 1, 1, 1).finished());
  controller.add_task(momentum, priorities ? 2 : 0);
  if (priorities) setup.posture->set_priority(3);
  std::vector<std::shared_ptr<Contact>> contacts;
  std::vector<std::shared_ptr<FrameTask>> swings;
  for (const char* foot : kFeet) {
    contacts.push_back(std::make_shared<PointContact>(robot, foot));
    controller.add_contact(contacts.back());
    swings.push_back(std::make_shared<FrameTask>(robot, foot, std::string("swing:") + foot, 1.0,
                                                 FrameTaskType::Position));
    swings.back()->set_priority(priorities ? 1 : 0);
  }
  ASSERT_EQ(controller.hierarchical(), priorities);

  auto tick = [&](int k) {
    q.tail(12) = q0.tail(12) + 1e-3 * std::sin(0.01 * k) * VectorXd::Ones(12);
    com.set_reference(c0 + Vector3d(0, 0.02 * std::sin(0.003 * k), 0));
    const Solution& sol = controller.step(q, v);
    ASSERT_TRUE(sol.ok()) << sol.message;
  };
  // A crawl's switches: lift-off removes the foot's contact and adds its swing task, touchdown
  // undoes it; the feet in the crawl order, so the contacts are re-added in another order than
  // the first one (they take back their places: the same five contact sets every cycle).
  auto step_with = [&](int foot, int ticks) {
    controller.remove_contact(kFeet[foot]);
    controller.add_task(swings[foot]);
    for (int k = 0; k < ticks; ++k) tick(k);
    controller.add_contact(contacts[foot]);
    controller.remove_task(swings[foot]->name());
    for (int k = 0; k < ticks; ++k) tick(k);
  };
  const int crawl_order[] = {0, 3, 2, 1};  // lf, rh, rf, lh
  // Warm-up: every shape once (4 feet, then each set of 3 feet with its swing task).
  for (int k = 0; k < 5; ++k) tick(k);
  for (int foot : crawl_order) step_with(foot, 5);
  BindingLimits limits(controller);

  const long n = count_allocations([&] {
    for (int cycle = 0; cycle < 2; ++cycle)
      for (int foot : crawl_order) step_with(foot, 25);
    limits.run(tick);
  });
  EXPECT_EQ(n, 0) << "heap allocations in 440 control steps" << (priorities ? " (4 levels)" : "");
}

TEST_P(Allocations, HyqStepsAndContactSwitchesAllocateNothing) { hyq_crawl_allocates_nothing(GetParam(), false); }

TEST_P(Allocations, HyqHierarchyWithContactSwitchesAllocatesNothing) {
  hyq_crawl_allocates_nothing(GetParam(), true);
}

TEST_P(Allocations, HyqHierarchyWithATolerance) {  // the levels' equality rows kept as bands
  hyq_crawl_allocates_nothing(GetParam(), true, 1e-3);
}

TEST_P(Allocations, TalosStandingAllocatesNothing) {
  // Soles (6-row legs), upper-body accelerations eliminated by the Schur reduction, limits that
  // start and stop binding; the humanoid tasks: a sole's CoP, the hands' relative placement, a
  // measured wrench on a hand.
  RobotModel robot = load("/talos_data/robots/talos_reduced.urdf", "/talos_data/srdf/talos.srdf");
  CoMPostureController setup(robot, GetParam(), 50.0, 14.0, "half_sitting");
  Controller& controller = setup.controller;
  CoMTask& com = *setup.com;
  const VectorXd &q = setup.q, &v = setup.v;
  const Vector3d& c0 = setup.c0;
  for (const char* sole : {"left_sole_link", "right_sole_link"})
    controller.add_contact(std::make_shared<SurfaceContact>(robot, sole, 0.2, 0.1));
  auto cop = std::make_shared<CoPTask>("left_sole_link", "cop", 1e-3);
  cop->set_reference(Eigen::Vector2d(0.02, 0.0));
  controller.add_task(cop);
  controller.add_task(std::make_shared<RelativeFrameTask>(robot, "arm_left_7_link", "arm_right_7_link", "hands",
                                                          0.1, FrameTaskType::Pose));
  Vector6d pull;
  pull << 10.0, 0.0, 20.0, 0.0, 0.0, 0.0;
  controller.set_external_wrench("arm_left_7_link", pull);
  auto tick = [&](int k) {
    com.set_reference(c0 + Vector3d(0, 0.02 * std::sin(0.01 * k), 0));
    const Solution& sol = controller.step(q, v);
    ASSERT_TRUE(sol.ok()) << sol.message;
  };
  for (int k = 0; k < 5; ++k) tick(k);
  BindingLimits limits(controller);
  const long n = count_allocations([&] {
    for (int k = 0; k < 50; ++k) tick(k);
    limits.run(tick);
  });
  EXPECT_EQ(n, 0) << "heap allocations in 90 control steps";
}

INSTANTIATE_TEST_SUITE_P(ActiveSetSolvers, Allocations, ::testing::Values("eiquadprog", "daqp", "auto"),
                         [](const auto& info) { return info.param; });

TEST(Allocations, ConvexMpcSolvesAllocateNothing) {
  // A 15 kg quadruped trotting: 10 steps of 0.03 s, a diagonal pair in the air half the time.
  ConvexMpcSettings s;
  s.mass = 15.0;
  s.inertia = Eigen::Vector3d(0.1, 0.25, 0.3).asDiagonal();
  s.max_normal_force = 300.0;
  ConvexMpc mpc(4, s);
  ConvexMpc::State x0 = ConvexMpc::State::Zero();
  x0(5) = 0.3;
  x0(9) = 0.5;
  MatrixXd x_ref = x0.replicate(1, s.horizon), contacts = MatrixXd::Ones(s.horizon, 4), feet(3, 4);
  feet << 0.19, 0.19, -0.19, -0.19, 0.12, -0.12, 0.12, -0.12, 0, 0, 0, 0;
  auto tick = [&](int k) {
    for (int j = 0; j < s.horizon; ++j) {
      const bool first_pair = ((k + j) / 8) % 2 == 0;
      contacts(j, 0) = contacts(j, 3) = first_pair ? 1.0 : 0.0;
      contacts(j, 1) = contacts(j, 2) = first_pair ? 0.0 : 1.0;
      x_ref(3, j) = 0.03 * (k + j + 1) * 0.5;
    }
    ASSERT_TRUE(mpc.solve(x0, x_ref, contacts, feet));
  };
  const MatrixXd standing = MatrixXd::Ones(s.horizon, 4);
  tick(0);
  ASSERT_TRUE(mpc.solve(x0, x_ref, standing, feet));  // the reduced QP of each contact count, made once
  const long n = count_allocations([&] {
    for (int k = 1; k < 30; ++k) tick(k);
    ASSERT_TRUE(mpc.solve(x0, x_ref, standing, feet));
  });
  EXPECT_EQ(n, 0) << "heap allocations in 30 MPC solves";
}
