#include "wbid/tasks/frame_task.hpp"

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace wbid {

namespace {
int task_dim(FrameTaskType type) { return type == FrameTaskType::Pose ? 6 : 3; }
int first_row(FrameTaskType type) { return type == FrameTaskType::Orientation ? 3 : 0; }

/// Rotation vector of R (log map), angle in [0, π].
Vector3d log3(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

void PlacementReference::assign(const Vector3d& p, const Matrix3d& R, const Vector6d& v, const Vector6d& a) {
  check_finite("frame reference position", p);
  check_finite("frame reference velocity", v);
  check_finite("frame reference acceleration", a);
  if (!R.allFinite() || (R.transpose() * R - Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument("wbid: frame reference rotation is not a rotation matrix");
  position = p;
  rotation = R;
  velocity = v;
  acceleration = a;
  set = true;
}

FrameTask::FrameTask(const RobotModel& robot, const std::string& frame, std::string name,
                     double weight, FrameTaskType type, Axes axes)
    : TrackingTask(name.empty() ? frame : std::move(name), weight, task_dim(type)),
      frame_(robot.frame_id(frame)),
      type_(type),
      axes_(axes),
      J_(MatrixXd::Zero(6, robot.nv())) {
  bind_robot(robot);
}

void FrameTask::set_reference(const Vector3d& position, const Matrix3d& rotation) {
  set_reference(position, rotation, Vector6d::Zero(), Vector6d::Zero());
}

void FrameTask::set_reference(const Vector3d& position, const Matrix3d& rotation,
                              const Vector6d& velocity, const Vector6d& acceleration) {
  ref_.assign(position, rotation, velocity, acceleration);
}

void FrameTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  const Matrix3d R = state.frame_rotation(frame_);
  if (!ref_.set) {  // hold the frame where it is
    ref_.position = state.frame_position(frame_);
    ref_.rotation = R;
    ref_.set = true;
  }
  state.frame_jacobian(frame_, Axes::World, J_);
  Vector6d velocity = state.frame_velocity(frame_, Axes::World);
  Vector6d drift = state.frame_drift(frame_, Axes::World);
  error_.head<3>() = ref_.position - state.frame_position(frame_);
  error_.tail<3>() = log3(ref_.rotation * R.transpose());
  if (axes_ == Axes::Local) {
    for (int k = 0; k < 2; ++k) {
      J_.middleRows<3>(3 * k) = R.transpose() * J_.middleRows<3>(3 * k);
      velocity.segment<3>(3 * k) = R.transpose() * velocity.segment<3>(3 * k);
      drift.segment<3>(3 * k) = R.transpose() * drift.segment<3>(3 * k);
      error_.segment<3>(3 * k) = R.transpose() * error_.segment<3>(3 * k);
    }
  }
  if (type_ == FrameTaskType::Position) error_.tail<3>().setZero();
  if (type_ == FrameTaskType::Orientation) error_.head<3>().setZero();

  const int r0 = first_row(type_);
  rows.resize(dim_, state.robot().nv(), 0, 0);
  rows.A_qdd = J_.middleRows(r0, dim_);
  const Vector6d velocity_error = ref_.velocity - velocity;  // fixed size: no temporary on the heap
  pd_reference(error_.segment(r0, dim_), velocity_error.segment(r0, dim_), ref_.acceleration.segment(r0, dim_),
               rows.lower);
  rows.lower -= drift.segment(r0, dim_);
  rows.upper = rows.lower;
  apply_mask(rows);
}

RelativeFrameTask::RelativeFrameTask(const RobotModel& robot, const std::string& frame_a,
                                     const std::string& frame_b, std::string name, double weight,
                                     FrameTaskType type)
    : TrackingTask(name.empty() ? frame_a + "-" + frame_b : std::move(name), weight, task_dim(type)),
      frame_a_(robot.frame_id(frame_a)),
      frame_b_(robot.frame_id(frame_b)),
      type_(type),
      Ja_(MatrixXd::Zero(6, robot.nv())),
      Jb_(MatrixXd::Zero(6, robot.nv())) {
  if (frame_a_ == frame_b_)
    throw std::invalid_argument("wbid: relative frame task '" + this->name() + "' needs two different frames");
  bind_robot(robot);
}

void RelativeFrameTask::set_reference(const Vector3d& offset, const Matrix3d& rotation) {
  set_reference(offset, rotation, Vector6d::Zero(), Vector6d::Zero());
}

void RelativeFrameTask::set_reference(const Vector3d& offset, const Matrix3d& rotation, const Vector6d& velocity,
                                      const Vector6d& acceleration) {
  ref_.assign(offset, rotation, velocity, acceleration);
}

void RelativeFrameTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  const Matrix3d Ra = state.frame_rotation(frame_a_), Rb = state.frame_rotation(frame_b_);
  const Vector3d d = state.frame_position(frame_a_) - state.frame_position(frame_b_);
  if (!ref_.set) {  // hold the relative placement
    ref_.position = d;
    ref_.rotation = Rb.transpose() * Ra;
    ref_.set = true;
  }
  state.frame_jacobian(frame_a_, Axes::World, Ja_);
  state.frame_jacobian(frame_b_, Axes::World, Jb_);
  const Vector6d velocity = state.frame_velocity(frame_a_, Axes::World) - state.frame_velocity(frame_b_, Axes::World);
  const Vector6d drift = state.frame_drift(frame_a_, Axes::World) - state.frame_drift(frame_b_, Axes::World);
  error_.head<3>() = ref_.position - d;
  error_.tail<3>() = log3(Rb * ref_.rotation * Ra.transpose());
  if (type_ == FrameTaskType::Position) error_.tail<3>().setZero();
  if (type_ == FrameTaskType::Orientation) error_.head<3>().setZero();

  const int r0 = first_row(type_);
  rows.resize(dim_, state.robot().nv(), 0, 0);
  rows.A_qdd = Ja_.middleRows(r0, dim_) - Jb_.middleRows(r0, dim_);
  const Vector6d velocity_error = ref_.velocity - velocity;
  pd_reference(error_.segment(r0, dim_), velocity_error.segment(r0, dim_), ref_.acceleration.segment(r0, dim_),
               rows.lower);
  rows.lower -= drift.segment(r0, dim_);
  rows.upper = rows.lower;
  apply_mask(rows);
}

}  // namespace wbid
