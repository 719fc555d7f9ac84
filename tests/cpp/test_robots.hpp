#pragma once
// Robot models of the C++ tests, from example-robot-data (WBID_ROBOTS_DIR, set by CMake).
#include <string>

#include "wbid/robot_model.hpp"

namespace wbid::test {

inline const std::string kRobots = WBID_ROBOTS_DIR;

/// HyQ's foot frames.
inline const char* const kHyqFeet[] = {"lf_foot", "lh_foot", "rf_foot", "rh_foot"};

/// HyQ with its SRDF's reference configurations ("standing").
inline RobotModel hyq() {
  RobotModel robot = RobotModel::from_urdf(kRobots + "/hyq_description/robots/hyq_no_sensors.urdf");
  robot.load_srdf(kRobots + "/hyq_description/srdf/hyq.srdf");
  return robot;
}

/// UR5 on a fixed base.
inline RobotModel ur5() {
  return RobotModel::from_urdf(kRobots + "/ur_description/urdf/ur5_robot.urdf", BaseType::Fixed);
}

}  // namespace wbid::test
