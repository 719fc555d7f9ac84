#include "wbid/tasks/momentum_task.hpp"

#include "wbid/robot_state.hpp"

namespace wbid {

MomentumTask::MomentumTask(std::string name, double weight) : TrackingTask(std::move(name), weight, 6) {}

void MomentumTask::set_reference(const Vector6d& momentum, const Vector6d& rate) {
  check_finite("momentum reference", momentum);
  check_finite("momentum rate reference", rate);
  h_des_ = momentum;
  rate_des_ = rate;
}

void MomentumTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  rows.resize(6, state.robot().nv(), 0, 0);
  rows.A_qdd = state.centroidal_map();
  error_ = h_des_ - state.centroidal_momentum();
  pd_reference(zero_, error_, rate_des_, rate_);  // ḣ_des + Kd (h_des − h)
  rows.lower = rate_ - state.centroidal_drift();
  rows.upper = rows.lower;
  apply_mask(rows);
}

}  // namespace wbid
