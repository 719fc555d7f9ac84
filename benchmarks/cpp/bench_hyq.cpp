// HyQ (or Talos) standing, C++ only: per-step time of Controller::step (median over N steps), for
// profiling (e.g. valgrind --tool=callgrind).
//   bench_hyq <robots dir> [steps] [solver] [hyq|hyq3|hyq-limits|talos]
// The problems are those of wbid.problems.hyq_standing / talos_standing; hyq3: HyQ on three feet
// with a position task on the fourth (a crawl's swing phase); hyq-limits: torque limits at 0.8 of
// the largest standing torque, so that they bind every tick (the whole QP is solved).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include <wbid/wbid.hpp>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <example-robot-data robots dir> [steps] [solver] [hyq|hyq3|hyq-limits|talos]\n";
    return 2;
  }
  const std::string robots = argv[1];
  const int steps = argc > 2 ? std::atoi(argv[2]) : 5000;
  const std::string name = argc > 4 ? argv[4] : "hyq";
  const bool talos = name == "talos", three_feet = name == "hyq3", limits = name == "hyq-limits";
  wbid::RobotModel robot = wbid::RobotModel::from_urdf(
      robots + (talos ? "/talos_data/robots/talos_reduced.urdf" : "/hyq_description/robots/hyq_no_sensors.urdf"));
  robot.load_srdf(robots + (talos ? "/talos_data/srdf/talos.srdf" : "/hyq_description/srdf/hyq.srdf"));
  wbid::ControllerSettings settings;
  if (argc > 3) settings.solver = argv[3];
  wbid::Controller controller(robot, settings);
  auto com = std::make_shared<wbid::CoMTask>("com", 1.0);
  com->set_kp(talos ? 50.0 : 100.0);
  com->set_kd(talos ? 14.0 : 20.0);
  auto posture = std::make_shared<wbid::PostureTask>(robot, "posture", 1e-2);
  posture->set_kp(10.0);
  posture->set_kd(6.0);
  controller.add_task(com);
  if (!talos) {
    auto trunk = std::make_shared<wbid::FrameTask>(robot, "trunk", "trunk", 0.5, wbid::FrameTaskType::Orientation);
    trunk->set_kp(100.0);
    trunk->set_kd(20.0);
    controller.add_task(trunk);
  }
  controller.add_task(posture);
  if (talos) {
    for (const char* sole : {"left_sole_link", "right_sole_link"})
      controller.add_contact(std::make_shared<wbid::SurfaceContact>(robot, sole, 0.2, 0.1));
  } else {
    for (const char* foot : {"lf_foot", "lh_foot", "rf_foot", "rh_foot"})
      if (!three_feet || std::string(foot) != "rh_foot")
        controller.add_contact(std::make_shared<wbid::PointContact>(robot, foot));
  }
  const wbid::VectorXd q0 = robot.reference_configuration(talos ? "half_sitting" : "standing");
  posture->set_reference_from_configuration(q0);
  const int na = robot.na();
  Eigen::VectorXd q = q0, v = Eigen::VectorXd::Zero(robot.nv());
  controller.update(q, v);
  const Eigen::Vector3d c0 = controller.state().com();
  if (limits) {
    controller.step(q, v);
    const Eigen::VectorXd tight = 0.8 * controller.solution().tau.cwiseAbs().maxCoeff() * Eigen::VectorXd::Ones(na);
    controller.torque_limits().set_limits(-tight, tight);
  }
  if (three_feet) {
    auto swing = std::make_shared<wbid::FrameTask>(robot, "rh_foot", "swing", 1.0, wbid::FrameTaskType::Position);
    swing->set_kp(100.0);
    swing->set_kd(20.0);
    swing->set_reference(controller.state().frame_position(robot.frame_id("rh_foot")) + Eigen::Vector3d(0, 0, 0.05),
                         Eigen::Matrix3d::Identity());
    controller.add_task(swing);
  }
  std::vector<double> total, update, build, solve;
  for (int k = 0; k < steps + 200; ++k) {
    q.tail(na) = q0.tail(na) + 1e-3 * std::sin(1e-3 * k) * Eigen::VectorXd::Ones(na);
    com->set_reference(c0 + Eigen::Vector3d(0, 0.02 * std::sin(3e-3 * k), 0));
    const wbid::Solution& sol = controller.step(q, v);
    if (!sol.ok()) {
      std::cerr << sol.message << "\n";
      return 1;
    }
    if (k < 200) continue;
    total.push_back(sol.timings.total);
    update.push_back(sol.timings.update);
    build.push_back(sol.timings.build);
    solve.push_back(sol.timings.solve);
  }
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  auto p99 = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x[static_cast<size_t>(0.99 * (x.size() - 1))];
  };
  std::cout << (talos ? "Talos" : three_feet ? "HyQ (3 feet)" : limits ? "HyQ (binding torque limits)" : "HyQ")
            << " standing, " << controller.settings().solver << ", " << steps << " steps: median "
            << median(total) << " us (update " << median(update) << ", build " << median(build)
            << ", solve " << median(solve) << "), p99 " << p99(total) << " us\n";
  return 0;
}
