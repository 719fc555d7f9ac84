#include "wbid/tasks/regularization_tasks.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>

#include "wbid/contacts/contact.hpp"
#include "wbid/robot_model.hpp"
#include "wbid/robot_state.hpp"
#include <string>

namespace wbid {

ContactForceTask::ContactForceTask(std::string contact, int dim, std::string name, double weight)
    : Task(name.empty() ? "force:" + contact : std::move(name), weight),
      contact_(std::move(contact)),
      dim_(dim),
      f_des_(VectorXd::Zero(dim)) {
  if (contact_.empty()) throw std::invalid_argument("wbid: a contact force task needs a contact name");
  if (dim != 3 && dim != 6) throw std::invalid_argument("wbid: a contact force has 3 or 6 entries");
}

void ContactForceTask::set_reference(const Eigen::Ref<const VectorXd>& force) {
  check_size("contact force reference", dim_, force.size());
  check_finite("contact force reference", force);
  f_des_ = force;
}

void ContactForceTask::compute(const RobotState&, const ContactSet& contacts, LinearRows& rows) {
  rows.resize(dim_, 0, 0, contacts.nf());
  rows.set_target(f_des_);
  const int i = contacts.index(contact_);
  if (i < 0) {  // contact not active: the force is not a variable, the task is void
    rows.lower.setZero();
    rows.upper.setZero();
    return;
  }
  if (contacts[i].net_force_dim() != dim_)
    throw std::invalid_argument("wbid: task '" + name() + "' has " + std::to_string(dim_) +
                                " rows but contact '" + contact_ + "' has a net force of size " +
                                std::to_string(contacts[i].net_force_dim()));
  rows.A_f.middleCols(contacts.offset(i), contacts[i].force_dim()) = contacts[i].net_force_map();
}

namespace {
int checked_size(int n, const char* what) {
  if (n < 0) throw std::invalid_argument(std::string("wbid: ") + what + " must be >= 0, not " + std::to_string(n));
  return n;
}
}  // namespace

TorqueTask::TorqueTask(int na, std::string name, double weight)
    : Task(std::move(name), weight), tau_des_(VectorXd::Zero(checked_size(na, "TorqueTask's na"))) {}

void TorqueTask::check_robot(const RobotModel& robot) const {
  if (dim() != robot.na())
    throw std::invalid_argument("wbid: torque task '" + name() + "' has " + std::to_string(dim()) +
                                " rows, but the robot " + robot.description() + " has " +
                                std::to_string(robot.na()) + " actuated joints (TorqueTask(robot.na))");
}

void TorqueTask::set_reference(const Eigen::Ref<const VectorXd>& tau) {
  check_size("torque reference", tau_des_.size(), tau.size());
  check_finite("torque reference", tau);
  tau_des_ = tau;
}

void TorqueTask::compute(const RobotState&, const ContactSet&, LinearRows& rows) {
  const int na = static_cast<int>(tau_des_.size());
  rows.resize_selection(na, LinearRows::Selection::Tau);
  for (int i = 0; i < na; ++i) rows.selection[i] = i;
  rows.set_target(tau_des_);
}

AccelerationRegularization::AccelerationRegularization(int nv, std::string name, double weight)
    : Task(std::move(name), weight), nv_(checked_size(nv, "AccelerationRegularization's nv")) {}

void AccelerationRegularization::compute(const RobotState&, const ContactSet&, LinearRows& rows) {
  rows.resize_selection(nv_, LinearRows::Selection::Qdd);
  for (int i = 0; i < nv_; ++i) rows.selection[i] = i;
  rows.lower.setZero();
  rows.upper.setZero();
}

ForceRegularization::ForceRegularization(std::string name, double weight)
    : Task(std::move(name), weight) {}

void ForceRegularization::set_weighting(ForceWeighting weighting) { weighting_ = weighting; }

void ForceRegularization::set_matrix(const Matrix3d& W) {
  if (!W.allFinite() || (W - W.transpose()).norm() > 1e-9 * (1 + W.norm()))
    throw std::invalid_argument("wbid: the force weighting matrix must be finite and symmetric");
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(W);
  if (eig.eigenvalues().minCoeff() < -1e-12)
    throw std::invalid_argument("wbid: the force weighting matrix must be positive semi-definite");
  // fᵀ W f = ‖W^½ f‖².
  sqrtW_ = eig.operatorSqrt();
  weighting_ = ForceWeighting::Matrix;
}

double robot_weight(const RobotModel& robot) {
  // m |g|, with the standard gravity for a model without it: the unit of a dimensionless force.
  const double g = robot.gravity().norm();
  return std::max(robot.mass(), 1e-3) * (g > 0 ? g : 9.81);
}

void ForceRegularization::compute(const RobotState& state, const ContactSet& contacts,
                                  LinearRows& rows) {
  const int nf = contacts.nf();
  const double F = robot_weight(state.robot());
  if (weighting_ == ForceWeighting::MinimizeTorques) {
    const int na = state.robot().na();
    dim_ = na;
    rows.resize_selection(na, LinearRows::Selection::Tau);
    for (int i = 0; i < na; ++i) rows.selection[i] = i;
  } else if (weighting_ == ForceWeighting::Identity) {
    dim_ = nf;
    rows.resize_selection(nf, LinearRows::Selection::F);
    for (int i = 0; i < nf; ++i) rows.selection[i] = i;
  } else {
    dim_ = nf;
    rows.resize(nf, 0, 0, nf);
    for (int k = 0; k < nf / 3; ++k) rows.A_f.block<3, 3>(3 * k, 3 * k) = sqrtW_;
  }
  rows.lower.setZero();
  rows.upper.setZero();
  // Forces per robot weight (torques per robot weight x 1 m): the weight is dimensionless.
  rows.weight_scale = 1.0 / (F * F);
}

}  // namespace wbid
