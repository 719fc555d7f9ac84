// A Panda arm reaches for a point with its hand, within its torque and joint limits: the C++
// twin of examples/arm_reach.py, whose comments say why each choice. No simulator: the
// controller's q̈ satisfies the model's dynamics M q̈ + h = τ, so integrating it (semi-implicit
// Euler, 1 kHz) simulates the arm under τ.
//   arm_reach <example-robot-data robots dir> [--quick]
// Prints "name = value" lines, which tests/python/test_cpp_package.py checks with Pinocchio.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <wbid/wbid.hpp>

namespace {

// One "name = value" line; vectors as [a, b, ...] (std::cout at full precision).
void show(const std::string& name, const Eigen::VectorXd& value, const std::string& comment = "") {
  std::cout << name << " = [";
  for (Eigen::Index i = 0; i < value.size(); ++i) std::cout << (i ? ", " : "") << value[i];
  std::cout << "]" << (comment.empty() ? "" : "  # " + comment) << "\n";
}

void show(const std::string& name, double value, const std::string& comment) {
  std::cout << name << " = " << value << "  # " << comment << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <example-robot-data robots dir> [--quick]\n";
    return 2;
  }
  const std::string robots = argv[1];
  const double seconds = argc > 2 && std::string(argv[2]) == "--quick" ? 1.0 : 2.0;
  const double dt = 1e-3;                               // s, the control period
  const Eigen::Vector3d offset(0.2, 0.3, -0.2);         // m, world: target = start + offset
  std::cout.precision(17);

  // A fixed base: q and v are the 9 joints.
  wbid::RobotModel robot = wbid::RobotModel::from_urdf(robots + "/panda_description/urdf/panda.urdf",
                                                       wbid::BaseType::Fixed);
  robot.load_srdf(robots + "/panda_description/srdf/panda.srdf");
  wbid::ControllerSettings settings;                    // torque limits: on by default
  settings.joint_limits.velocity = settings.joint_limits.position = true;
  settings.joint_limits.dt = 0.05;                      // s, the limits' horizon
  wbid::Controller controller(robot, settings);

  auto hand = std::make_shared<wbid::FrameTask>(robot, "panda_hand_tcp", "hand", 1.0,
                                                wbid::FrameTaskType::Position);
  hand->set_kp(100.0);                                  // critically damped, ω = 10 rad/s
  hand->set_kd(20.0);
  auto posture = std::make_shared<wbid::PostureTask>(robot, "posture", 1e-4);
  posture->set_kp(10.0);
  posture->set_kd(6.3);
  controller.add_task(hand);
  controller.add_task(posture);

  Eigen::VectorXd q = robot.reference_configuration("default");
  Eigen::VectorXd v = Eigen::VectorXd::Zero(robot.nv());
  posture->set_reference_from_configuration(q);
  controller.update(q, v);                              // kinematics at q: the hand's start
  const int hand_id = robot.frame_id("panda_hand_tcp");
  const Eigen::Vector3d start = controller.state().frame_position(hand_id);
  const Eigen::Vector3d target = start + offset;
  hand->set_reference(target, Eigen::Matrix3d::Identity());  // (a position task: no rotation)

  double tau_ratio_max = 0.0;
  const int ticks = static_cast<int>(std::lround(seconds / dt));
  for (int k = 0; k < ticks; ++k) {
    const wbid::Solution& solution = controller.step(q, v);
    if (!solution.ok()) {
      std::cerr << "the QP failed: " << solution.message << "\n";
      return 1;
    }
    const double tau_ratio = solution.tau.cwiseAbs().cwiseQuotient(robot.effort_limit()).maxCoeff();
    tau_ratio_max = std::max(tau_ratio_max, tau_ratio);
    v += dt * solution.qdd;                             // semi-implicit Euler: v first, then q
    q += dt * v;                                        // (every joint is 1-DoF: q and v align)
  }

  // The controller's answer at the final state, printed with it for the tests.
  const wbid::Solution& solution = controller.step(q, v);
  show("hand_start", start, "m, world");
  show("target", target, "m, world");
  const double error = (controller.state().frame_position(hand_id) - target).norm();
  show("hand_error", error, "m, |hand - target| at the end");
  show("tau_ratio_max", tau_ratio_max, "max over the run of |tau| / effort limit");
  show("q", q);
  show("v", v);
  show("qdd", solution.qdd);
  show("tau", solution.tau);
  return 0;
}
