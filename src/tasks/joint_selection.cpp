#include "joint_selection.hpp"

#include <stdexcept>

namespace wbid {

void select_joints(const RobotModel& robot, const std::vector<std::string>& joints,
                   const std::string& owner, Eigen::VectorXi& v_index, Eigen::VectorXi& q_index) {
  for (size_t i = 0; i < joints.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (joints[i] == joints[k])
        throw std::invalid_argument("wbid: " + owner + ": joint '" + joints[i] + "' is selected twice");
  const int n = selected_joint_count(robot, joints);
  v_index.resize(n);
  q_index.resize(n);
  for (int i = 0; i < n; ++i) {
    const int a = joints.empty() ? i : robot.actuated_index(joints[i]);
    v_index[i] = robot.base_dofs() + a;
    q_index[i] = robot.actuated_position_index()[a];
    if (q_index[i] < 0)
      throw std::invalid_argument("wbid: " + owner + " supports 1-DoF joints only ('" +
                                  robot.actuated_joint_names()[a] + "' is not)");
  }
}

}  // namespace wbid
