#pragma once
// CoPTask: a sole's centre of pressure at a point of the sole. With the contact's net wrench in the
// sole frame [f; τ] (moments about its origin), the CoP p = (−τ_y, τ_x) / f_z; the task asks for
// the moments about p_des to vanish, rows linear in the contact's forces:
//   τ_x − p_y f_z = 0,   τ_y + p_x f_z = 0   (N m),
// so an unloaded sole (f_z → 0) costs nothing wherever its CoP would be.
#include <string>

#include "wbid/tasks/task.hpp"

namespace wbid {

class CoPTask : public Task {
 public:
  /// `contact`: the name of a surface contact (a 6-D net wrench); the reference is the sole's
  /// centre (0, 0) until set_reference.
  explicit CoPTask(std::string contact, std::string name = "", double weight = 1.0);
  int dim() const override { return 2; }
  /// The desired CoP (m) in the contact frame's x, y (the sole's plane).
  void set_reference(const Eigen::Vector2d& cop);
  const Eigen::Vector2d& reference() const { return cop_des_; }
  const std::string& contact() const { return contact_; }
  /// Void (no rows) while the contact is not active; throws std::invalid_argument for a point
  /// contact (no moments).
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  std::string contact_;
  Eigen::Vector2d cop_des_ = Eigen::Vector2d::Zero();
};

}  // namespace wbid
