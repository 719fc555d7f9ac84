#include "wbid/tasks/posture_task.hpp"

#include <stdexcept>

#include "wbid/robot_state.hpp"
#include "joint_selection.hpp"

namespace wbid {

PostureTask::PostureTask(const RobotModel& robot, std::string name, double weight,
                         const std::vector<std::string>& joints)
    : TrackingTask(std::move(name), weight, selected_joint_count(robot, joints)) {
  bind_robot(robot);
  select_joints(robot, joints, "PostureTask '" + this->name() + "'", v_index_, q_index_);
  q_des_.setZero(dim_);
  v_des_.setZero(dim_);
  a_des_.setZero(dim_);
  e_.setZero(dim_);
  edot_.setZero(dim_);
}

void PostureTask::set_reference(const Eigen::Ref<const VectorXd>& q_des) {
  set_reference(q_des, VectorXd::Zero(dim_), VectorXd::Zero(dim_));
}

void PostureTask::set_reference(const Eigen::Ref<const VectorXd>& q_des,
                                const Eigen::Ref<const VectorXd>& v_des,
                                const Eigen::Ref<const VectorXd>& a_des) {
  check_size("posture reference q", dim_, q_des.size());
  check_size("posture reference v", dim_, v_des.size());
  check_size("posture reference a", dim_, a_des.size());
  check_finite("posture reference", q_des);
  check_finite("posture reference", v_des);
  check_finite("posture reference", a_des);
  q_des_ = q_des;
  v_des_ = v_des;
  a_des_ = a_des;
  has_reference_ = true;
}

void PostureTask::set_reference_from_configuration(const Eigen::Ref<const VectorXd>& q) {
  VectorXd q_des(dim_);
  for (int i = 0; i < dim_; ++i) {
    if (q_index_[i] >= q.size())
      throw std::invalid_argument("wbid: the configuration has size " + std::to_string(q.size()) +
                                  ", too short for this robot's joints");
    q_des[i] = q[q_index_[i]];
  }
  set_reference(q_des);
}

void PostureTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  if (!has_reference_) {  // hold the joints where they are
    for (int i = 0; i < dim_; ++i) q_des_[i] = state.q()[q_index_[i]];
    has_reference_ = true;
  }
  rows.resize_selection(dim_, LinearRows::Selection::Qdd);
  for (int i = 0; i < dim_; ++i) {
    rows.selection[i] = v_index_[i];
    e_[i] = q_des_[i] - state.q()[q_index_[i]];
    edot_[i] = v_des_[i] - state.v()[v_index_[i]];
  }
  pd_reference(e_, edot_, a_des_, rows.lower);
  rows.upper = rows.lower;
  apply_mask(rows);
}

}  // namespace wbid
