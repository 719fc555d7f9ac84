#include "wbid/robot_state.hpp"

#include <stdexcept>

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

namespace wbid {

// Pinocchio's wheels hold its algorithms compiled for Eigen::Ref arguments and 6 x n Jacobians
// (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): passing exactly those types links to them instead of
// instantiating the algorithms here (that made this file a minute or more of every build).
using ConstRef = Eigen::Ref<const Eigen::VectorXd>;

struct RobotState::Impl {
  explicit Impl(const pinocchio::Model& model) : data(model), J(6, model.nv) {}
  pinocchio::Data data;
  pinocchio::Data::Matrix6x J;  // getFrameJacobian's output
};

RobotState::RobotState(const RobotModel& robot)
    : robot_(robot), impl_(std::make_unique<Impl>(robot.pinocchio_model())) {
  const int nv = robot.nv();
  q_ = robot.neutral_configuration();
  v_.setZero(nv);
  h_.setZero(nv);
  Jcom_.setZero(3, nv);
  com_.setZero();
  vcom_.setZero();
  acom_drift_.setZero();
}

RobotState::~RobotState() = default;
RobotState::RobotState(RobotState&&) noexcept = default;
RobotState& RobotState::operator=(RobotState&&) noexcept = default;

void RobotState::update(RefConstVector q, RefConstVector v) {
  robot_.check_configuration(q);
  robot_.check_velocity(v);
  q_ = q;
  v_ = v;
  if (robot_.floating_base()) {
    const double norm = q_.segment<4>(3).norm();
    if (std::abs(norm - 1.0) > 1e-3)
      throw std::invalid_argument("wbid: the base quaternion q[3:7] has norm " + std::to_string(norm) +
                                  ", expected 1");
    q_.segment<4>(3) /= norm;
  }
  const auto& model = robot_.pinocchio_model();
  auto& data = impl_->data;
  // crba in WORLD convention also gives the joint Jacobians data.J and the centroidal momentum
  // matrix data.Ag, whose linear rows are m J_com.
  pinocchio::crba(model, data, ConstRef(q_), pinocchio::Convention::WORLD);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
  Jcom_ = data.Ag.topRows<3>() / robot_.mass();
  h_ = pinocchio::nonLinearEffects(model, data, ConstRef(q_), ConstRef(v_));
  // nle's forward pass left the joint velocities and a_gf, the accelerations at q̈ = 0 plus the
  // uniform field −g (a_gf[0]) seen from each joint: removing the latter gives the drifts J̇ q̇
  // without a separate kinematics pass (crba gave the placements oMi).
  const pinocchio::Motion a0 = data.a_gf[0];
  data.a[0].setZero();
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model.njoints); ++i)
    data.a[i] = data.a_gf[i] - data.oMi[i].actInv(a0);
  // CoM, its velocity and its drift J̇_com q̇ from that pass.
  pinocchio::centerOfMass(model, data, pinocchio::ACCELERATION, false);
  com_ = data.com[0];
  vcom_ = data.vcom[0];
  acom_drift_ = data.acom[0];
}

// Frame placements from their joint's, on demand: a robot has many more frames than the few a
// controller reads (HyQ: updateFramePlacements was a tenth of the model update).
const MatrixXd& RobotState::M() const { return impl_->data.M; }  // symmetrised by update

Vector3d RobotState::frame_position(int frame) const {
  robot_.check_frame(frame);
  const auto& f = robot_.pinocchio_model().frames[frame];
  return impl_->data.oMi[f.parentJoint].act(f.placement.translation());
}
Matrix3d RobotState::frame_rotation(int frame) const {
  robot_.check_frame(frame);
  const auto& f = robot_.pinocchio_model().frames[frame];
  return impl_->data.oMi[f.parentJoint].rotation() * f.placement.rotation();
}

// crba's WORLD convention leaves A_g about the CoM in data.Ag.
const Matrix6Xd& RobotState::centroidal_map() const { return impl_->data.Ag; }

Vector6d RobotState::centroidal_momentum() const { return impl_->data.Ag * v_; }

Vector6d RobotState::centroidal_drift() const {
  // Σ_i oMi (I_i a_i + v_i ×* I_i v_i) with the joints' velocities and q̈ = 0 accelerations of
  // update's pass, summed at the world origin, then moved to the CoM.
  const auto& model = robot_.pinocchio_model();
  const auto& data = impl_->data;
  pinocchio::Force total = pinocchio::Force::Zero();
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model.njoints); ++i) {
    const auto& I = model.inertias[i];
    total += data.oMi[i].act(I * data.a[i] + data.v[i].cross(I * data.v[i]));
  }
  Vector6d out;
  out.head<3>() = total.linear();
  out.tail<3>() = total.angular() - com_.cross(total.linear());
  return out;
}

namespace {
pinocchio::ReferenceFrame to_pinocchio(Axes axes) {
  return axes == Axes::World ? pinocchio::LOCAL_WORLD_ALIGNED : pinocchio::LOCAL;
}
}  // namespace

void RobotState::frame_jacobian(int frame, Axes axes, Eigen::Ref<MatrixXd> J) const {
  robot_.check_frame(frame);
  if (J.rows() != 6 || J.cols() != robot_.nv())
    throw std::invalid_argument("wbid: frame_jacobian needs a 6 x nv matrix");
  auto& Jf = impl_->J;
  Jf.setZero();  // getFrameJacobian fills the columns of the frame's support only
  pinocchio::getFrameJacobian(robot_.pinocchio_model(), impl_->data,
                              static_cast<pinocchio::FrameIndex>(frame), to_pinocchio(axes), Jf);
  J = Jf;
}

Vector6d RobotState::frame_velocity(int frame, Axes axes) const {
  robot_.check_frame(frame);
  return pinocchio::getFrameVelocity(robot_.pinocchio_model(), impl_->data,
                                     static_cast<pinocchio::FrameIndex>(frame), to_pinocchio(axes))
      .toVector();
}

Vector6d RobotState::frame_drift(int frame, Axes axes) const {
  robot_.check_frame(frame);
  return pinocchio::getFrameClassicalAcceleration(robot_.pinocchio_model(), impl_->data,
                                                  static_cast<pinocchio::FrameIndex>(frame),
                                                  to_pinocchio(axes))
      .toVector();
}

}  // namespace wbid
