// HyQ stands on its four feet and shifts its centre of mass 5 cm sideways: the C++ twin of
// examples/quadruped_stand.py (whose comments say why each choice), simulated the same way.
//   quadruped_shift <example-robot-data robots dir> [--quick]  (tests/python/test_cpp_package.py)
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <wbid/wbid.hpp>

namespace {

void show(const std::string& name, const Eigen::VectorXd& value, const std::string& comment = "") {
  std::cout << name << " = [";
  for (Eigen::Index i = 0; i < value.size(); ++i) std::cout << (i ? ", " : "") << value[i];
  std::cout << "]" << (comment.empty() ? "" : "  # " + comment) << "\n";
}

// q ⊕ v dt, to first order in dt: the base moves by its (LOCAL) velocity in its own axes and
// turns by exp(ω dt) ≈ the quaternion (1, ω dt / 2) (q stores x, y, z, w); the joints add.
Eigen::VectorXd integrate(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double dt) {
  Eigen::VectorXd out = q;
  const Eigen::Quaterniond rotation(q[6], q[3], q[4], q[5]);  // (w, x, y, z)
  out.head<3>() += rotation * (dt * v.head<3>());
  const Eigen::Vector3d half = 0.5 * dt * v.segment<3>(3);
  out.segment<4>(3) = (rotation * Eigen::Quaterniond(1.0, half.x(), half.y(), half.z())).normalized().coeffs();
  out.tail(q.size() - 7) += dt * v.tail(v.size() - 6);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <example-robot-data robots dir> [--quick]\n";
    return 2;
  }
  const std::string robots = argv[1];
  const double scale = argc > 2 && std::string(argv[2]) == "--quick" ? 0.5 : 1.0;
  const double duration = 1.0 * scale, hold = 0.5 * scale, dt = 1e-3;  // s: the shift, standing still
  const Eigen::Vector3d shift(0.0, -0.05, 0.0);                       // m, world: to the right
  std::cout.precision(17);

  wbid::RobotModel robot = wbid::RobotModel::from_urdf(robots + "/hyq_description/robots/hyq_no_sensors.urdf");
  robot.load_srdf(robots + "/hyq_description/srdf/hyq.srdf");
  wbid::Controller controller(robot);                                 // reduced, torque limits on
  auto com = std::make_shared<wbid::CoMTask>("com", 1.0);
  com->set_kp(100.0);
  com->set_kd(20.0);
  auto trunk = std::make_shared<wbid::FrameTask>(robot, "trunk", "trunk", 0.5, wbid::FrameTaskType::Orientation);
  trunk->set_kp(100.0);
  trunk->set_kd(20.0);
  auto posture = std::make_shared<wbid::PostureTask>(robot, "posture", 1e-3);
  posture->set_kp(10.0);
  posture->set_kd(6.0);
  controller.add_task(com);
  controller.add_task(trunk);
  controller.add_task(posture);
  const char* feet[] = {"lf_foot", "lh_foot", "rf_foot", "rh_foot"};
  for (const char* foot : feet)  // μ = 0.7, the inner (conservative) friction pyramid
    controller.add_contact(std::make_shared<wbid::PointContact>(robot, foot, "", 0.7));

  Eigen::VectorXd q = robot.reference_configuration("standing"), v = Eigen::VectorXd::Zero(robot.nv());
  posture->set_reference_from_configuration(q);
  controller.update(q, v);
  const Eigen::Vector3d start = controller.state().com();
  trunk->set_reference(Eigen::Vector3d::Zero(), controller.state().frame_rotation(robot.frame_id("trunk")));

  for (int k = 0; k < static_cast<int>(std::lround((duration + hold) / dt)); ++k) {
    // Quintic s(x) = 10x³ - 15x⁴ + 6x⁵, x = t / duration: at rest, zero acceleration at both ends.
    const double x = std::min(k * dt / duration, 1.0), s = x * x * x * (10 - 15 * x + 6 * x * x);
    const double ds = 30 * x * x * (1 - x) * (1 - x) / duration;       // ds/dt, 0 from x = 1 on
    const double dds = 60 * x * (1 - x) * (1 - 2 * x) / (duration * duration);
    com->set_reference(start + s * shift, ds * shift, dds * shift);
    const wbid::Solution& solution = controller.step(q, v);
    if (!solution.ok()) {
      std::cerr << "the QP failed: " << solution.message << "\n";
      return 1;
    }
    v += dt * solution.qdd;                                           // semi-implicit Euler
    q = integrate(q, v, dt);
  }

  const wbid::Solution& solution = controller.step(q, v);  // at the final state, for the tests
  double sum_fz = 0;
  for (const char* foot : feet) sum_fz += controller.contact_force(foot).z();
  show("com_shift_commanded", shift, "m, world");
  show("com_shift", controller.state().com() - start, "m, the CoM's displacement");
  std::cout << "com_error = " << com->error().norm() << "  # m, |c_ref - c| at the end\n";
  std::cout << "sum_fz = " << sum_fz << "  # N, the feet's vertical forces\n";
  std::cout << "m_g = " << -robot.mass() * robot.gravity().z() << "  # N, HyQ's weight\n";
  for (const char* foot : feet) show(std::string("f_") + foot, controller.contact_force(foot), "N, world");
  show("q", q);
  show("v", v);
  show("qdd", solution.qdd);
  show("tau", solution.tau);
  return 0;
}
