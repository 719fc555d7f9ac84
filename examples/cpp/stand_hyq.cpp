// HyQ standing on four feet: one control step, printing torques and contact forces.
//   stand_hyq <robots dir of example-robot-data>
#include <iostream>
#include <memory>

#include <wbid/wbid.hpp>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <example-robot-data robots dir>\n";
    return 2;
  }
  const std::string robots = argv[1];
  wbid::RobotModel robot = wbid::RobotModel::from_urdf(robots + "/hyq_description/robots/hyq_no_sensors.urdf");
  robot.load_srdf(robots + "/hyq_description/srdf/hyq.srdf");

  wbid::Controller controller(robot);
  auto com = std::make_shared<wbid::CoMTask>("com", 1.0);
  com->set_kp(100.0);
  com->set_kd(20.0);
  auto posture = std::make_shared<wbid::PostureTask>(robot, "posture", 1e-2);
  posture->set_kp(10.0);
  posture->set_kd(6.0);
  controller.add_task(com);
  controller.add_task(posture);
  const char* feet[] = {"lf_foot", "lh_foot", "rf_foot", "rh_foot"};
  for (const char* foot : feet) controller.add_contact(std::make_shared<wbid::PointContact>(robot, foot));

  const Eigen::VectorXd q = robot.reference_configuration("standing");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(robot.nv());
  controller.update(q, v);
  com->set_reference(controller.state().com());
  posture->set_reference_from_configuration(q);
  const wbid::Solution& sol = controller.step(q, v);
  if (!sol.ok()) {
    std::cerr << "QP failed: " << sol.message << "\n";
    return 1;
  }
  std::cout << "tau = " << sol.tau.transpose() << "\n";
  double total = 0;
  for (const char* foot : feet) {
    const Eigen::VectorXd f = controller.contact_force(foot);
    total += f.z();
    std::cout << foot << " force = " << f.transpose() << "\n";
  }
  std::cout << "sum Fz = " << total << " N, m g = " << robot.mass() * 9.81 << " N\n";
  std::cout << "step time = " << sol.timings.total << " us\n";
  return 0;
}
