#include "wbid/tasks/task.hpp"

#include <cmath>
#include <stdexcept>

#include "wbid/robot_model.hpp"
#include "wbid/tasks/tracking_task.hpp"

namespace wbid {

void check_size(const char* what, Eigen::Index expected, Eigen::Index got) {
  if (expected != got)
    throw std::invalid_argument(std::string("wbid: ") + what + " has size " + std::to_string(got) +
                                ", expected " + std::to_string(expected));
}

void check_finite(const char* what, const Eigen::Ref<const VectorXd>& x) {
  if (!x.allFinite()) throw std::invalid_argument(std::string("wbid: ") + what + " is not finite");
}

void check_gain(const char* what, const Eigen::Ref<const VectorXd>& x) {
  if (!x.allFinite() || (x.array() < 0).any())
    throw std::invalid_argument(std::string("wbid: ") + what + " must be finite and >= 0");
}

Task::Task(std::string name, double weight) : name_(std::move(name)) {
  if (name_.empty()) throw std::invalid_argument("wbid: a task needs a name");
  set_weight(weight);
}

void Task::set_priority(int priority) {
  if (priority < 0)
    throw std::invalid_argument("wbid: task '" + name_ + "': priority must be >= 0 (0 is the highest), got " +
                                std::to_string(priority));
  priority_ = priority;
}

void Task::bind_robot(const RobotModel& robot) {
  robot_signature_ = robot.signature();
  robot_description_ = robot.description();
}

void Task::check_robot(const RobotModel& robot) const {
  if (robot_signature_ != 0 && robot_signature_ != robot.signature())
    throw std::invalid_argument("wbid: task '" + name_ + "' was built for the robot " + robot_description_ +
                                ", not for this controller's robot " + robot.description());
}

void Task::set_weight(double weight) {
  if (!(weight >= 0) || !std::isfinite(weight))
    throw std::invalid_argument("wbid: task '" + name_ + "': the weight must be finite and >= 0");
  weight_ = weight;
}

TrackingTask::TrackingTask(std::string name, double weight, int dim)
    : Task(std::move(name), weight),
      dim_(dim),
      kp_(VectorXd::Zero(dim)),
      kd_(VectorXd::Zero(dim)),
      mask_(VectorXd::Ones(dim)) {}

void TrackingTask::set_kp(const Eigen::Ref<const VectorXd>& kp) {
  check_size("kp", dim_, kp.size());
  check_gain("kp", kp);
  kp_ = kp;
}

void TrackingTask::set_kd(const Eigen::Ref<const VectorXd>& kd) {
  check_size("kd", dim_, kd.size());
  check_gain("kd", kd);
  kd_ = kd;
}

void TrackingTask::set_mask(const Eigen::Ref<const VectorXd>& mask) {
  check_size("mask", dim_, mask.size());
  for (Eigen::Index i = 0; i < mask.size(); ++i)
    if (mask[i] != 0.0 && mask[i] != 1.0)
      throw std::invalid_argument("wbid: a task mask holds 0 or 1 per axis");
  mask_ = mask;
}

void TrackingTask::pd_reference(const Eigen::Ref<const VectorXd>& e,
                                const Eigen::Ref<const VectorXd>& edot,
                                const Eigen::Ref<const VectorXd>& a_des,
                                Eigen::Ref<VectorXd> out) const {
  out = a_des + kp_.cwiseProduct(e) + kd_.cwiseProduct(edot);
}

void TrackingTask::apply_mask(LinearRows& rows) const {
  if ((mask_.array() == 1.0).all()) return;
  for (int i = 0; i < dim_; ++i) {
    if (mask_[i] != 0.0) continue;
    if (rows.is_selection()) rows.selection[i] = -1;
    if (rows.A_qdd.cols()) rows.A_qdd.row(i).setZero();
    if (rows.A_tau.cols()) rows.A_tau.row(i).setZero();
    if (rows.A_f.cols()) rows.A_f.row(i).setZero();
    rows.lower[i] = rows.upper[i] = 0.0;
  }
}

}  // namespace wbid
