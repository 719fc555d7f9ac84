#pragma once
// Torque limits τ_min <= τ <= τ_max (default: ± the URDF effort).
#include "wbid/constraints/constraint.hpp"
#include "wbid/robot_model.hpp"

namespace wbid {

class TorqueLimits : public Constraint {
 public:
  explicit TorqueLimits(const RobotModel& robot, std::string name = "torque_limits");
  void set_limits(const Eigen::Ref<const VectorXd>& tau_min, const Eigen::Ref<const VectorXd>& tau_max);
  const VectorXd& tau_min() const { return tau_min_; }
  const VectorXd& tau_max() const { return tau_max_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  VectorXd tau_min_, tau_max_;
};

}  // namespace wbid
