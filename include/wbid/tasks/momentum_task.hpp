#pragma once
// Centroidal momentum task: A_g q̈ + Ȧ_g q̇ = ḣ_ref, rows [linear; angular] about the CoM (world
// axes), with ḣ_ref = ḣ_des + Kd (h_des − h). Momentum has no position, so Kp is unused; the
// linear rows are m times the CoM's acceleration (a CoMTask tracks its position). The use a
// humanoid needs: the angular rows alone (mask 0 0 0 1 1 1) with h_des = 0 damp the angular
// momentum, so a swinging arm does not tip the robot over its soles.
#include "wbid/tasks/tracking_task.hpp"

namespace wbid {

class MomentumTask : public TrackingTask {
 public:
  explicit MomentumTask(std::string name = "momentum", double weight = 1.0);
  /// Desired momentum h_des and rate ḣ_des [linear; angular] (default 0: damp it to rest).
  void set_reference(const Vector6d& momentum, const Vector6d& rate = Vector6d::Zero());
  const Vector6d& momentum_reference() const { return h_des_; }
  /// Last h_des − h.
  const Vector6d& error() const { return error_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  Vector6d h_des_ = Vector6d::Zero(), rate_des_ = Vector6d::Zero(), error_ = Vector6d::Zero();
  Vector6d rate_ = Vector6d::Zero(), zero_ = Vector6d::Zero();  // fixed-size: no allocation per tick
};

}  // namespace wbid
