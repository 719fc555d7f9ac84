#pragma once
// Joint feasibility limits as bounds on the actuated q̈, each on/off, over a horizon dT:
//   acceleration: q̈_min <= q̈ <= q̈_max;
//   velocity:     (q̇_min − q̇) / dT <= q̈ <= (q̇_max − q̇) / dT       (constant q̈ over dT);
//   position:     2 (q_min − q − dT q̇) / dT² <= q̈ <= 2 (q_max − q − dT q̇) / dT².
// The rows carry the tightest bound; the report names the limit that binds.
#include "wbid/constraints/constraint.hpp"
#include "wbid/robot_model.hpp"

namespace wbid {

/// The position bound q + dT q̇ + dT² q̈ / 2 <= q_max acts, while it binds, as a PD law of damping
/// ratio 1/√2: a joint arriving at speed v passes q_max by up to ≈ 0.067 v dT (examples/tutorial/
/// 03_limits.py); limits set that much inside stop it short of the true ones.
struct JointLimitSettings {
  bool acceleration = false;
  bool velocity = false;
  bool position = false;
  double dt = 0.01;  // horizon dT (s)
};

class JointLimits : public Constraint {
 public:
  enum class Source : unsigned char { None, Acceleration, Velocity, Position };

  JointLimits(const RobotModel& robot, const JointLimitSettings& settings = {},
              std::string name = "joint_limits");
  void set_settings(const JointLimitSettings& settings);
  const JointLimitSettings& settings() const { return settings_; }
  /// Symmetric acceleration limit, or per joint (size na); default: none (inf).
  void set_acceleration_limit(const Eigen::Ref<const VectorXd>& qdd_max);
  void set_velocity_limit(const Eigen::Ref<const VectorXd>& v_max);
  void set_position_limits(const Eigen::Ref<const VectorXd>& q_min, const Eigen::Ref<const VectorXd>& q_max);

  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;
  const char* bound_source(int row, bool upper) const override;
  /// Index of the first joint whose bounds cross (lower > upper) at the last compute, or -1.
  int conflicting_joint() const { return conflict_; }

 private:
  int base_dofs_;
  Eigen::VectorXi q_index_;
  JointLimitSettings settings_;
  VectorXd qdd_max_, v_max_, q_min_, q_max_;
  Eigen::Matrix<Source, Eigen::Dynamic, 1> lower_source_, upper_source_;
  int conflict_ = -1;
};

}  // namespace wbid
