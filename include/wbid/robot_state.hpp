#pragma once
// RobotState: the per-tick dynamics and kinematics of one robot (the workspace of a controller).
// `update(q, v)` runs the Pinocchio algorithms once; tasks and contacts then read M, h, frame
// Jacobians and drifts (J̇ q̇) from here. No allocation in `update` after construction.
#include <memory>

#include "wbid/fwd.hpp"
#include "wbid/robot_model.hpp"

namespace wbid {

/// Axes in which a 6D quantity is expressed: WORLD-aligned axes at the frame origin
/// (Pinocchio's LOCAL_WORLD_ALIGNED), or the frame's own LOCAL axes.
enum class Axes { World, Local };

class RobotState {
 public:
  explicit RobotState(const RobotModel& robot);
  ~RobotState();
  RobotState(RobotState&&) noexcept;
  RobotState& operator=(RobotState&&) noexcept;

  /// Validates (size, finiteness, unit quaternion to 1e-6 after normalisation) and computes
  /// M, h, joint Jacobians, frame placements, drifts, CoM quantities.
  void update(RefConstVector q, RefConstVector v);

  const RobotModel& robot() const { return robot_; }
  const VectorXd& q() const { return q_; }
  const VectorXd& v() const { return v_; }
  /// Joint-space inertia matrix (symmetric, nv x nv) and nonlinear effects h = C(q,v) v + g(q).
  const MatrixXd& M() const;
  const VectorXd& h() const { return h_; }
  /// h −= g: a known generalized force g (an external wrench's Jᵀ w) joins the dynamics
  /// M q̈ + h = Sᵀτ + J_cᵀ f + g until the next update (Controller::set_external_wrench).
  void subtract_from_bias(const Eigen::Ref<const VectorXd>& g) { h_ -= g; }

  /// World position and rotation (frame -> world) of a frame.
  Vector3d frame_position(int frame) const;
  Matrix3d frame_rotation(int frame) const;
  /// 6 x nv Jacobian [linear; angular] at the frame origin, in the given axes.
  void frame_jacobian(int frame, Axes axes, Eigen::Ref<MatrixXd> J) const;
  /// Spatial velocity [linear; angular] of the frame origin in the given axes.
  Vector6d frame_velocity(int frame, Axes axes) const;
  /// J̇ q̇ of the frame origin: classical acceleration [linear; angular] at q̈ = 0.
  Vector6d frame_drift(int frame, Axes axes) const;

  const Vector3d& com() const { return com_; }
  const Vector3d& com_velocity() const { return vcom_; }
  const Vector3d& com_drift() const { return acom_drift_; }
  const Matrix3Xd& com_jacobian() const { return Jcom_; }

  /// Centroidal momentum matrix A_g (6 x nv, [linear; angular] about the CoM, world axes):
  /// h = A_g v is the robot's momentum, ḣ = A_g q̈ + Ȧ_g q̇ the total external wrench at the CoM.
  const Matrix6Xd& centroidal_map() const;
  /// h = A_g v.
  Vector6d centroidal_momentum() const;
  /// Ȧ_g q̇, the momentum rate at q̈ = 0 (computed on demand from this tick's kinematics).
  Vector6d centroidal_drift() const;

 private:
  struct Impl;
  RobotModel robot_;
  std::unique_ptr<Impl> impl_;
  VectorXd q_, v_, h_;
  Vector3d com_, vcom_, acom_drift_;
  Matrix3Xd Jcom_;
};

}  // namespace wbid
