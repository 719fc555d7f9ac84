// A fixed-rate control loop in C++, as a real-time user runs wbid: HyQ sways its CoM and lifts one
// foot after the other (contact switches), one Controller::step per tick at 1 kHz, and prints the
// step's timing distribution — the controller's own time (Solution::timings) and the wall time of
// the call — and how late the ticks started. The robot is the model itself (the state integrated
// from the controller's q̈), so the loop needs no simulator; a driver would read (q, v) from the
// robot and send Solution::tau instead.
//   control_loop <example-robot-data robots dir> [--seconds S] [--priorities] [--spin | --free] [--quick]
// --priorities: CoM ≻ swing foot ≻ trunk ≻ posture (strict levels) instead of weights.
// --spin: wait for the next tick by spinning on the clock instead of sleeping (the core stays busy:
// no idle state to wake from). --free: no wait at all (a benchmark's tight loop).
// Run it on an idle core (e.g. `taskset -c 1 chrt -f 80 ./control_loop ...` where allowed): the
// tail is the machine's as much as the step's. tests/python/test_cpp_package.py runs --quick.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <wbid/wbid.hpp>

namespace {

using Clock = std::chrono::steady_clock;

// q ⊕ v dt to first order: the base moves by its local velocity and turns by (1, ω dt / 2).
Eigen::VectorXd integrate(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double dt) {
  Eigen::VectorXd out = q;
  const Eigen::Quaterniond rotation(q[6], q[3], q[4], q[5]);
  out.head<3>() += rotation * (dt * v.head<3>());
  const Eigen::Vector3d half = 0.5 * dt * v.segment<3>(3);
  out.segment<4>(3) = (rotation * Eigen::Quaterniond(1.0, half.x(), half.y(), half.z())).normalized().coeffs();
  out.tail(q.size() - 7) += dt * v.tail(v.size() - 6);
  return out;
}

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(p / 100.0 * values.size()))];
}

void report(const std::string& name, const std::vector<double>& t) {
  std::cout << name << ": median " << percentile(t, 50) << "  p90 " << percentile(t, 90) << "  p99 "
            << percentile(t, 99) << "  p99.9 " << percentile(t, 99.9) << "  max "
            << *std::max_element(t.begin(), t.end()) << "  (us)\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <example-robot-data robots dir> [--seconds S] [--priorities] [--spin | --free] [--quick]\n";
    return 2;
  }
  const std::string robots = argv[1];
  double seconds = 10.0;
  bool priorities = false, free = false, spin = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") seconds = 2.0;
    if (arg == "--priorities") priorities = true;
    if (arg == "--free") free = true;
    if (arg == "--spin") spin = true;
    if (arg == "--seconds" && i + 1 < argc) seconds = std::atof(argv[++i]);
  }
  const double dt = 1e-3;  // s: 1 kHz
  const int ticks = static_cast<int>(std::lround(seconds / dt));

  wbid::RobotModel robot = wbid::RobotModel::from_urdf(robots + "/hyq_description/robots/hyq_no_sensors.urdf");
  robot.load_srdf(robots + "/hyq_description/srdf/hyq.srdf");
  wbid::Controller controller(robot);
  auto com = std::make_shared<wbid::CoMTask>("com", 1.0);
  com->set_kp(100.0), com->set_kd(20.0);
  auto trunk = std::make_shared<wbid::FrameTask>(robot, "trunk", "trunk", 0.5, wbid::FrameTaskType::Orientation);
  trunk->set_kp(100.0), trunk->set_kd(20.0);
  auto posture = std::make_shared<wbid::PostureTask>(robot, "posture", 1e-2);
  posture->set_kp(10.0), posture->set_kd(6.0);
  controller.add_task(com, 0);
  controller.add_task(trunk, priorities ? 2 : 0);
  controller.add_task(posture, priorities ? 3 : 0);
  const std::vector<std::string> feet = {"lf_foot", "rh_foot", "rf_foot", "lh_foot"};  // a crawl's order
  std::vector<std::shared_ptr<wbid::Contact>> contacts;
  std::vector<std::shared_ptr<wbid::FrameTask>> swings;
  for (const std::string& foot : feet) {
    contacts.push_back(std::make_shared<wbid::PointContact>(robot, foot, "", 0.7));
    controller.add_contact(contacts.back());
    swings.push_back(std::make_shared<wbid::FrameTask>(robot, foot, "swing", 1.0, wbid::FrameTaskType::Position));
    swings.back()->set_kp(200.0), swings.back()->set_kd(30.0);
    swings.back()->set_priority(priorities ? 1 : 0);
  }
  Eigen::VectorXd q = robot.reference_configuration("standing"), v = Eigen::VectorXd::Zero(robot.nv());
  posture->set_reference_from_configuration(q);
  controller.update(q, v);
  const Eigen::Vector3d c0 = controller.state().com();
  trunk->set_reference(Eigen::Vector3d::Zero(), controller.state().frame_rotation(robot.frame_id("trunk")));

  // A crawl's rhythm, 0.6 s per foot: the CoM leans 4 cm away from the next foot (0.2 s), the foot
  // lifts 4 cm and comes back (0.2 s: its contact removed, its swing task added), the CoM returns
  // (0.2 s). The switches are ticks like any other.
  const int period = 600, lift = 200, land = 400;
  Eigen::Vector3d foot0 = Eigen::Vector3d::Zero();
  std::vector<double> step_us, call_us, late_us;
  step_us.reserve(ticks), call_us.reserve(ticks), late_us.reserve(ticks);
  int failures = 0, switches = 0;
  double com_error = 0;  // the largest |c_ref − c| of the run
  std::vector<Eigen::Vector3d> feet0;
  for (const std::string& foot : feet) feet0.push_back(controller.state().frame_position(robot.frame_id(foot)));
  auto next = Clock::now();
  for (int k = 0; k < ticks; ++k) {
    if (spin)
      while (Clock::now() < next) {
      }
    else if (!free)
      std::this_thread::sleep_until(next);
    late_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - next).count());
    next += std::chrono::microseconds(1000);
    const int phase = k % period, leg = (k / period) % 4;
    if (phase == lift) {
      controller.update(q, v);  // (the lifting foot's position at lift-off)
      foot0 = controller.state().frame_position(robot.frame_id(feet[leg]));
      controller.remove_contact(feet[leg]);
      controller.add_task(swings[leg]);
      ++switches;
    } else if (phase == land) {
      // Touchdown: the plant's inelastic impact stops the foot (v ← v − M⁻¹Jᵀ (J M⁻¹ Jᵀ)⁻¹ J v);
      // the contact constraint holds accelerations only, so a foot landing at speed would slide.
      controller.update(q, v);
      Eigen::MatrixXd J(6, robot.nv());
      controller.state().frame_jacobian(robot.frame_id(feet[leg]), wbid::Axes::World, J);
      const Eigen::MatrixXd Jp = J.topRows(3), MinvJt = controller.state().M().ldlt().solve(Jp.transpose());
      v -= MinvJt * (Jp * MinvJt).ldlt().solve(Jp * v);
      controller.remove_task("swing");
      controller.add_contact(contacts[leg]);
      ++switches;
    }
    // s: 0 → 1 → 1 → 0, a half cosine each way (its rate ds and acceleration dds fed forward).
    const double T = 1e-3 * lift, w = M_PI / T, t = 1e-3 * (phase < lift ? phase : phase - land);
    double s = 1.0, ds = 0.0, dds = 0.0;
    if (phase < lift || phase >= land) {
      const double sign = phase < lift ? 1.0 : -1.0;
      s = phase < lift ? 0.5 * (1 - std::cos(w * t)) : 0.5 * (1 + std::cos(w * t));
      ds = sign * 0.5 * w * std::sin(w * t);
      dds = sign * 0.5 * w * w * std::cos(w * t);
    }
    // (lf, rh, rf, lh: away from the lifted foot, towards the other three)
    const Eigen::Vector3d away(leg == 0 || leg == 2 ? -0.03 : 0.03, leg == 0 || leg == 3 ? -0.03 : 0.03, 0.0);
    com->set_reference(c0 + s * away, ds * away, dds * away);
    if (phase >= lift && phase < land) {  // a 4 cm bump, at rest at both ends: (1 − cos) / 2
      const double ws = 2 * M_PI / (1e-3 * (land - lift)), ts = 1e-3 * (phase - lift);
      wbid::Vector6d velocity = wbid::Vector6d::Zero(), acceleration = wbid::Vector6d::Zero();
      velocity[2] = 0.02 * ws * std::sin(ws * ts);
      acceleration[2] = 0.02 * ws * ws * std::cos(ws * ts);
      swings[leg]->set_reference(foot0 + Eigen::Vector3d(0, 0, 0.02 * (1 - std::cos(ws * ts))),
                                 Eigen::Matrix3d::Identity(), velocity, acceleration);
    }
    const auto t0 = Clock::now();
    const wbid::Solution& solution = controller.step(q, v);
    call_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    step_us.push_back(solution.timings.total);
    com_error = std::max(com_error, com->error().norm());
    if (!solution.ok()) {
      if (failures++ == 0) std::cerr << "tick " << k << ": " << solution.message << "\n";
      continue;
    }
    v += dt * solution.qdd;  // the "robot": the model, semi-implicit Euler
    q = integrate(q, v, dt);
  }
  std::cout << "ticks = " << ticks << "  # " << (free ? "free-running" : spin ? "at 1 kHz, spinning" : "at 1 kHz, sleeping") << ", "
            << (priorities ? "4 strict levels" : "weighted") << "\n";
  std::cout << "contact_switches = " << switches << "\n";
  std::cout << "failures = " << failures << "\n";
  controller.update(q, v);
  double drift = 0;  // every foot is in contact again at the end: where it started?
  for (size_t i = 0; i < feet.size(); ++i)
    drift = std::max(drift, (controller.state().frame_position(robot.frame_id(feet[i])) - feet0[i]).norm());
  std::cout << "com_error_max = " << com_error << "  # m, |c_ref - c| over the run\n";
  std::cout << "feet_drift = " << drift << "  # m, the feet's largest displacement, start to end\n";
  report("step (Solution::timings.total)", step_us);
  report("call (wall time of step())", call_us);
  if (!free) report("tick start lateness", late_us);
  std::cout << "deadline_misses = "
            << std::count_if(call_us.begin(), call_us.end(), [](double t) { return t > 1000.0; })
            << "  # steps longer than the 1 ms period\n";
  return failures == 0 ? 0 : 1;
}
