#pragma once
// FrameTask (task-space inverse dynamics) on a frame's pose, position or orientation:
//   J q̈ + J̇ q̇ = ẍ_ref,  ẍ_ref = ẍ_des + Kp e + Kd (ẋ_des − ẋ),
// with e = p_des − p (position) and e = log(R_des Rᵀ) (orientation, world axes), all expressed
// in World axes (at the frame origin) or in the frame's Local axes. Rows: [linear; angular].
#include <string>

#include "wbid/robot_state.hpp"
#include "wbid/tasks/tracking_task.hpp"

namespace wbid {

enum class FrameTaskType { Pose, Position, Orientation };

/// A frame task's desired placement (a position, or a relative task's offset; a rotation), its
/// velocity and acceleration ([linear; angular]), and whether it was set. `assign` checks them.
struct PlacementReference {
  Vector3d position = Vector3d::Zero();
  Matrix3d rotation = Matrix3d::Identity();
  Vector6d velocity = Vector6d::Zero(), acceleration = Vector6d::Zero();
  bool set = false;
  /// Throws std::invalid_argument for non-finite entries or a rotation that is not one.
  void assign(const Vector3d& p, const Matrix3d& R, const Vector6d& v, const Vector6d& a);
};

class FrameTask : public TrackingTask {
 public:
  FrameTask(const RobotModel& robot, const std::string& frame, std::string name = "",
            double weight = 1.0, FrameTaskType type = FrameTaskType::Pose, Axes axes = Axes::World);

  /// Desired world placement; velocity and acceleration ([linear; angular], task axes) default 0.
  /// Without a reference the task holds the frame where it is at its first compute.
  /// (The rotation is not used by a Position task.)
  void set_reference(const Vector3d& position, const Matrix3d& rotation = Matrix3d::Identity());
  void set_reference(const Vector3d& position, const Matrix3d& rotation, const Vector6d& velocity,
                     const Vector6d& acceleration);
  int frame_id() const { return frame_; }
  FrameTaskType type() const { return type_; }
  Axes axes() const { return axes_; }
  const Vector3d& position_reference() const { return ref_.position; }
  const Matrix3d& rotation_reference() const { return ref_.rotation; }
  /// Last computed error [e_lin; e_ang] (task axes; the unused part is 0).
  const Vector6d& error() const { return error_; }

  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  int frame_;
  FrameTaskType type_;
  Axes axes_;
  PlacementReference ref_;
  Vector6d error_ = Vector6d::Zero();
  MatrixXd J_;
};

/// RelativeFrameTask: frame a's placement relative to frame b (e.g. two hands holding one
/// object), world axes: (J_a − J_b) q̈ + (J̇_a − J̇_b) q̇ = ẍ_ref, the errors e = d_des − (p_a − p_b)
/// (position) and e = log(R_b R_des R_aᵀ) (orientation: R_des is a's rotation in b's frame).
/// Rows [linear; angular] as FrameTask's.
class RelativeFrameTask : public TrackingTask {
 public:
  RelativeFrameTask(const RobotModel& robot, const std::string& frame_a, const std::string& frame_b,
                    std::string name = "", double weight = 1.0, FrameTaskType type = FrameTaskType::Position);
  /// Desired p_a − p_b (world axes, m) and R_bᵀ R_a; relative velocity and acceleration
  /// ([linear; angular], world axes) default 0. Without a reference the task holds the frames'
  /// relative placement at its first compute.
  void set_reference(const Vector3d& offset, const Matrix3d& rotation = Matrix3d::Identity());
  void set_reference(const Vector3d& offset, const Matrix3d& rotation, const Vector6d& velocity,
                     const Vector6d& acceleration);
  int frame_a() const { return frame_a_; }
  int frame_b() const { return frame_b_; }
  FrameTaskType type() const { return type_; }
  const Vector3d& offset_reference() const { return ref_.position; }
  const Matrix3d& rotation_reference() const { return ref_.rotation; }
  /// Last computed error [e_lin; e_ang] (world axes; the unused part is 0).
  const Vector6d& error() const { return error_; }

  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  int frame_a_, frame_b_;
  FrameTaskType type_;
  PlacementReference ref_;  // position: the offset of a from b
  Vector6d error_ = Vector6d::Zero();
  MatrixXd Ja_, Jb_;
};

}  // namespace wbid
