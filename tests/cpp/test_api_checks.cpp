// The API boundary: every misuse gets an exception naming the problem, never undefined behaviour.
// (The sanitizer build runs these too: an out-of-bounds read fails it even where it would not crash.)
#include <gtest/gtest.h>

#include "test_robots.hpp"
#include "wbid/wbid.hpp"

using namespace wbid;
using namespace wbid::test;

namespace {

/// The message of the exception `f` throws as E (fails the test if it throws nothing or another).
template <typename E, typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no exception";
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(ApiChecks, FrameIndicesAreChecked) {
  const RobotModel robot = hyq();
  RobotState state(robot);
  state.update(robot.reference_configuration("standing"), VectorXd::Zero(robot.nv()));
  const int n = static_cast<int>(robot.frame_names().size());
  for (int bad : {-1, n, n + 1000}) {
    EXPECT_TRUE(contains(message_of<std::out_of_range>([&] { state.frame_position(bad); }), "out of range"));
    EXPECT_THROW(state.frame_rotation(bad), std::out_of_range);
    EXPECT_THROW(state.frame_velocity(bad, Axes::World), std::out_of_range);
    EXPECT_THROW(state.frame_drift(bad, Axes::Local), std::out_of_range);
    MatrixXd J(6, robot.nv());
    EXPECT_THROW(state.frame_jacobian(bad, Axes::World, J), std::out_of_range);
    EXPECT_THROW(robot.frame_name(bad), std::out_of_range);
  }
  MatrixXd wrong(3, robot.nv());
  EXPECT_THROW(state.frame_jacobian(0, Axes::World, wrong), std::invalid_argument);
  // The last valid frame works and agrees with its name.
  EXPECT_EQ(robot.frame_id(robot.frame_name(n - 1)), n - 1);
  EXPECT_TRUE(state.frame_position(n - 1).allFinite());
}

TEST(ApiChecks, ObjectsOfAnotherRobotAreRejected) {
  const RobotModel a = hyq(), arm = ur5();
  Controller controller(a);
  const std::string msg = message_of<std::invalid_argument>(
      [&] { controller.add_task(std::make_shared<PostureTask>(arm)); });
  EXPECT_TRUE(contains(msg, "built for the robot")) << msg;
  EXPECT_THROW(controller.add_task(std::make_shared<FrameTask>(arm, "tool0")), std::invalid_argument);
  Controller arm_controller(arm);
  EXPECT_THROW(arm_controller.add_contact(std::make_shared<PointContact>(a, "lf_foot")), std::invalid_argument);
  EXPECT_TRUE(arm_controller.contacts().size() == 0);
  // Another load of the same URDF has the same structure: accepted.
  const RobotModel b = hyq();
  EXPECT_EQ(a.signature(), b.signature());
  EXPECT_NE(a.signature(), arm.signature());
  controller.add_task(std::make_shared<PostureTask>(b));
  controller.add_contact(std::make_shared<PointContact>(b, "lf_foot"));
}

TEST(ApiChecks, LinearRowsSizesAreChecked) {
  LinearRows rows;
  EXPECT_THROW(rows.resize(-1, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(rows.resize(2, -3, 0, 0), std::invalid_argument);
  rows.resize(2, 3, 0, 1);
  EXPECT_EQ(rows.rows(), 2);
  EXPECT_EQ(rows.A_qdd.cols(), 3);
}

TEST(ApiChecks, TorqueTaskSizeIsChecked) {
  const RobotModel robot = hyq();
  Controller controller(robot);
  for (int na : {3, 40}) {
    const std::string msg = message_of<std::invalid_argument>(
        [&] { controller.add_task(std::make_shared<TorqueTask>(na, "torque" + std::to_string(na))); });
    EXPECT_TRUE(contains(msg, "12 actuated joints")) << msg;
  }
  EXPECT_THROW(TorqueTask(-1), std::invalid_argument);
  controller.add_task(std::make_shared<TorqueTask>(robot.na()));
}

TEST(ApiChecks, GainsAndLimitsRejectNegativeAndNan) {
  const RobotModel robot = hyq();
  CoMTask com;
  EXPECT_THROW(com.set_kp(-1.0), std::invalid_argument);
  EXPECT_THROW(com.set_kd(std::nan("")), std::invalid_argument);
  EXPECT_THROW(com.set_kp(Vector3d(1, -2, 3)), std::invalid_argument);
  EXPECT_THROW(com.set_kp(VectorXd::Ones(4)), std::invalid_argument);  // size
  com.set_kp(0.0);
  Controller controller(robot);
  const VectorXd nan = VectorXd::Constant(robot.na(), std::nan(""));
  EXPECT_THROW(controller.joint_limits().set_velocity_limit(nan), std::invalid_argument);
  EXPECT_THROW(controller.joint_limits().set_acceleration_limit(nan), std::invalid_argument);
  EXPECT_THROW(controller.joint_limits().set_position_limits(nan, nan), std::invalid_argument);
  EXPECT_THROW(controller.torque_limits().set_limits(nan, nan), std::invalid_argument);
  JointLimitSettings settings;
  settings.dt = kInfinity;
  EXPECT_THROW(controller.joint_limits().set_settings(settings), std::invalid_argument);
  PointContact foot(robot, "lf_foot");
  EXPECT_THROW(foot.set_drift_gains(-1, 0), std::invalid_argument);
  EXPECT_THROW(foot.set_drift_gains(kInfinity, 0), std::invalid_argument);
  EXPECT_THROW(foot.set_normal_force_bounds(std::nan(""), 10), std::invalid_argument);
  EXPECT_THROW(foot.set_reference(Vector3d::Constant(std::nan(""))), std::invalid_argument);
  EXPECT_THROW(foot.set_reference(Vector3d::Zero(), 2 * Matrix3d::Identity()), std::invalid_argument);
  FrictionCone cone;
  cone.facets = 1 << 30;  // would allocate gigabytes
  EXPECT_THROW(foot.set_friction_cone(cone), std::invalid_argument);
}

TEST(ApiChecks, PostureJointsAreDistinct) {
  const RobotModel robot = hyq();
  const auto& names = robot.actuated_joint_names();
  const std::string msg = message_of<std::invalid_argument>(
      [&] { PostureTask(robot, "posture", 1.0, {names[0], names[1], names[0]}); });
  EXPECT_TRUE(contains(msg, "selected twice")) << msg;
  EXPECT_THROW(PostureTask(robot, "posture", 1.0, {"no_such_joint"}), std::invalid_argument);
}

TEST(ApiChecks, ContactForceTaskNeedsAnActiveContact) {
  const RobotModel robot = hyq();
  Controller controller(robot);
  EXPECT_THROW(controller.add_task(std::make_shared<ContactForceTask>("lf_foot", 3)), std::invalid_argument);
  controller.add_contact(std::make_shared<PointContact>(robot, "lf_foot"));
  EXPECT_THROW(controller.add_task(std::make_shared<ContactForceTask>("lf_foot", 6)), std::invalid_argument);
  controller.add_task(std::make_shared<ContactForceTask>("lf_foot", 3));
  controller.remove_contact("lf_foot");  // the task stays, void while the contact is away
  EXPECT_TRUE(controller.has_task("force:lf_foot"));
}

TEST(ApiChecks, SurfaceContactPointsSpanAnArea) {
  const RobotModel robot = hyq();
  const std::vector<Vector3d> line = {Vector3d(0, 0, 0), Vector3d(0.1, 0, 0), Vector3d(0.2, 0, 0)};
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([&] { SurfaceContact(robot, "lf_foot", line); }),
                       "collinear"));
  const std::vector<Vector3d> same = {Vector3d(0, 0, 0), Vector3d(0, 0, 0), Vector3d(0, 0, 0)};
  EXPECT_THROW(SurfaceContact(robot, "lf_foot", same), std::invalid_argument);
  const std::vector<Vector3d> tilted = {Vector3d(0, 0, 0), Vector3d(0.1, 0, 0), Vector3d(0, 0.1, 0.05)};
  EXPECT_THROW(SurfaceContact(robot, "lf_foot", tilted), std::invalid_argument);
  EXPECT_THROW(SurfaceContact(robot, "lf_foot", 0.1, std::nan("")), std::invalid_argument);
  SurfaceContact(robot, "lf_foot", 0.1, 0.05);
}

TEST(ApiChecks, ModelsWithoutValidMassAreRejected) {
  const std::string massless = R"(<robot name="r"><link name="base"/><link name="l1"/>
    <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit effort="1" velocity="1" lower="-1" upper="1"/></joint></robot>)";
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([&] { RobotModel::from_urdf_string(massless); }),
                       "no mass"));
  const std::string negative = R"(<robot name="r"><link name="base"><inertial><mass value="-2"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>)";
  EXPECT_THROW(RobotModel::from_urdf_string(negative), std::invalid_argument);
}

TEST(ApiChecks, UnknownNamesThrow) {
  const RobotModel robot = hyq();
  Controller controller(robot);
  EXPECT_THROW(controller.task("nosuch"), std::invalid_argument);
  EXPECT_THROW(controller.contact("nosuch"), std::invalid_argument);
  EXPECT_THROW(controller.remove_task("nosuch"), std::invalid_argument);
  EXPECT_THROW(controller.remove_contact("nosuch"), std::invalid_argument);
  EXPECT_THROW(controller.contact_force("nosuch"), std::invalid_argument);
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([&] { make_solver("proxqp"); }), "removed"));
  EXPECT_THROW(controller.set_solver("nosuch"), std::invalid_argument);
  // A second constraint named "joint_limits".
  EXPECT_THROW(controller.add_constraint(std::make_shared<JointLimits>(robot)), std::invalid_argument);
}

TEST(ApiChecks, TasksWithoutReferenceHoldTheFirstState) {
  // Without set_reference a CoM task holds the CoM where it was, not at the world origin.
  const RobotModel robot = hyq();
  Controller controller(robot);
  auto com = std::make_shared<CoMTask>();
  com->set_kp(100.0);
  com->set_kd(20.0);
  controller.add_task(com);
  auto posture = std::make_shared<PostureTask>(robot, "posture", 1e-2);
  controller.add_task(posture);
  for (const char* foot : kHyqFeet) controller.add_contact(std::make_shared<PointContact>(robot, foot));
  const VectorXd q = robot.reference_configuration("standing");
  const Solution& sol = controller.step(q, VectorXd::Zero(robot.nv()));
  ASSERT_TRUE(sol.ok()) << sol.message;
  EXPECT_LT((com->position_reference() - controller.state().com()).norm(), 1e-12);
  EXPECT_LT((posture->q_des() - q.tail(robot.na())).norm(), 1e-12);
  // Holding a static pose: the CoM acceleration is the regularisation bias only (not kp · 0.6 m).
  EXPECT_LT((controller.state().com_jacobian() * sol.qdd + controller.state().com_drift()).norm(), 5e-3);
}

namespace {
/// A user task whose rows do not match the robot: a bug in user code, reported by name.
class MalformedTask : public Task {
 public:
  explicit MalformedTask(int cols) : Task("malformed", 1.0), cols_(cols) {}
  int dim() const override { return 2; }
  void compute(const RobotState&, const ContactSet&, LinearRows& rows) override {
    rows.resize(2, cols_, 0, 0);
  }

 private:
  int cols_;
};
class BadSelectionTask : public Task {
 public:
  BadSelectionTask() : Task("bad_selection", 1.0) {}
  int dim() const override { return 1; }
  void compute(const RobotState&, const ContactSet&, LinearRows& rows) override {
    rows.resize_selection(1, LinearRows::Selection::Tau);
    rows.selection[0] = 1000;
    rows.set_target(VectorXd::Zero(1));
  }
};
}  // namespace

TEST(ApiChecks, MalformedUserRowsAreReported) {
  const RobotModel robot = hyq();
  const VectorXd q = robot.reference_configuration("standing");
  for (auto task : std::vector<std::shared_ptr<Task>>{std::make_shared<MalformedTask>(robot.nv() + 5),
                                                      std::make_shared<BadSelectionTask>()}) {
    Controller controller(robot);
    controller.add_task(task);
    const std::string msg = message_of<std::logic_error>([&] { controller.step(q, VectorXd::Zero(robot.nv())); });
    EXPECT_TRUE(contains(msg, task->name())) << msg;
  }
}

TEST(ApiChecks, SolutionOutlivesAFormulationChange) {
  // A Solution reference from step stays readable after the workspaces are replaced.
  const RobotModel robot = hyq();
  Controller controller(robot);
  for (const char* foot : kHyqFeet) controller.add_contact(std::make_shared<PointContact>(robot, foot));
  const VectorXd q = robot.reference_configuration("standing");
  const Solution& sol = controller.step(q, VectorXd::Zero(robot.nv()));
  ASSERT_TRUE(sol.ok());
  const VectorXd tau = sol.tau;
  controller.set_formulation(FormulationType::Full);
  controller.set_solver("eiquadprog");
  ASSERT_TRUE(controller.step(q, VectorXd::Constant(robot.nv(), 0.1)).ok());
  EXPECT_EQ(sol.tau, tau);  // read under ASan: a freed workspace would be reported
}

TEST(ApiChecks, BadlyScaledProblemsFailCleanly) {
  // Found by the fuzz: a friction coefficient of 2.85e16 made eiquadprog loop forever.
  const RobotModel robot = hyq();
  EXPECT_THROW(PointContact(robot, "lf_foot", "", 2.85e16), std::invalid_argument);
  EXPECT_THROW(PointContact(robot, "lf_foot", "", 1001.0), std::invalid_argument);
  PointContact(robot, "lf_foot", "", 1000.0);
  for (const char* solver : {"eiquadprog", "daqp", "auto"}) {
    ControllerSettings settings;
    settings.solver = solver;
    Controller controller(robot, settings);
    auto com = std::make_shared<CoMTask>();
    com->set_kp(1e200);
    com->set_reference(Vector3d(1.0, 0.0, 0.6));
    controller.add_task(com);
    for (const char* foot : kHyqFeet) controller.add_contact(std::make_shared<PointContact>(robot, foot));
    const Solution& sol = controller.step(robot.reference_configuration("standing"), VectorXd::Zero(robot.nv()));
    EXPECT_EQ(sol.status, SolveStatus::NumericalError) << solver;
    EXPECT_TRUE(contains(sol.message, "badly scaled")) << sol.message;
    EXPECT_EQ(sol.tau.norm(), 0.0);
  }
}
