#pragma once
// The joints a joint-space task acts on (PostureTask, JointRangeTask): their indices in v and q.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wbid/robot_model.hpp"

namespace wbid {

/// Number of joints selected by `joints` (empty: every actuated joint).
inline int selected_joint_count(const RobotModel& robot, const std::vector<std::string>& joints) {
  return joints.empty() ? robot.na() : static_cast<int>(joints.size());
}

/// Fills v_index and q_index of the selected actuated joints (empty: all, in model order).
/// Throws std::invalid_argument naming `owner` for an unknown or repeated joint, or one that
/// is not 1-DoF.
void select_joints(const RobotModel& robot, const std::vector<std::string>& joints,
                   const std::string& owner, Eigen::VectorXi& v_index, Eigen::VectorXi& q_index);

}  // namespace wbid
