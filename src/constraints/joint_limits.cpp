#include "wbid/constraints/joint_limits.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "wbid/robot_state.hpp"
#include "wbid/tasks/task.hpp"

namespace wbid {

JointLimits::JointLimits(const RobotModel& robot, const JointLimitSettings& settings, std::string name)
    : Constraint(std::move(name)),
      base_dofs_(robot.base_dofs()),
      q_index_(robot.actuated_position_index()),
      qdd_max_(VectorXd::Constant(robot.na(), kInfinity)),
      v_max_(robot.velocity_limit()),
      q_min_(robot.lower_position_limit()),
      q_max_(robot.upper_position_limit()) {
  set_settings(settings);
  lower_source_.setConstant(robot.na(), Source::None);
  upper_source_.setConstant(robot.na(), Source::None);
}

void JointLimits::set_settings(const JointLimitSettings& settings) {
  if (!(settings.dt > 0) || !std::isfinite(settings.dt))
    throw std::invalid_argument("wbid: the joint-limit horizon dt must be finite and > 0");
  settings_ = settings;
  set_enabled(settings.acceleration || settings.velocity || settings.position);
}

void JointLimits::set_acceleration_limit(const Eigen::Ref<const VectorXd>& qdd_max) {
  check_size("acceleration limit", qdd_max_.size(), qdd_max.size());
  if (!(qdd_max.array() >= 0).all()) throw std::invalid_argument("wbid: acceleration limits must be >= 0 (inf: none), not NaN");
  qdd_max_ = qdd_max;
}

void JointLimits::set_velocity_limit(const Eigen::Ref<const VectorXd>& v_max) {
  check_size("velocity limit", v_max_.size(), v_max.size());
  if (!(v_max.array() >= 0).all()) throw std::invalid_argument("wbid: velocity limits must be >= 0 (inf: none), not NaN");
  v_max_ = v_max;
}

void JointLimits::set_position_limits(const Eigen::Ref<const VectorXd>& q_min,
                                      const Eigen::Ref<const VectorXd>& q_max) {
  check_size("lower position limit", q_min_.size(), q_min.size());
  check_size("upper position limit", q_max_.size(), q_max.size());
  if (!(q_min.array() <= q_max.array()).all())
    throw std::invalid_argument("wbid: position limits need q_min <= q_max (+-inf: none), not NaN");
  q_min_ = q_min;
  q_max_ = q_max;
}

void JointLimits::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  const int na = static_cast<int>(qdd_max_.size());
  // It reads q and v by its own robot's indices: another robot's state would be read out of bounds.
  if (state.robot().nv() != base_dofs_ + na || state.robot().na() != na)
    throw std::invalid_argument("wbid: joint limits '" + name() + "' were built for a robot with " +
                                std::to_string(na) + " actuated joints, not for " + state.robot().description());
  const double dt = settings_.dt;
  rows.resize_selection(na, LinearRows::Selection::Qdd);
  lower_source_.setConstant(Source::None);
  upper_source_.setConstant(Source::None);
  auto tighten = [&](int i, double lo, double hi, Source source) {
    if (lo > rows.lower[i]) rows.lower[i] = lo, lower_source_[i] = source;
    if (hi < rows.upper[i]) rows.upper[i] = hi, upper_source_[i] = source;
  };
  conflict_ = -1;
  for (int i = 0; i < na; ++i) {
    const int iv = base_dofs_ + i;
    rows.selection[i] = iv;
    const double v = state.v()[iv];
    if (settings_.acceleration) tighten(i, -qdd_max_[i], qdd_max_[i], Source::Acceleration);
    if (settings_.velocity) tighten(i, (-v_max_[i] - v) / dt, (v_max_[i] - v) / dt, Source::Velocity);
    if (settings_.position && q_index_[i] >= 0) {
      const double q = state.q()[q_index_[i]];
      tighten(i, 2 * (q_min_[i] - q - dt * v) / (dt * dt), 2 * (q_max_[i] - q - dt * v) / (dt * dt),
              Source::Position);
    }
    if (rows.lower[i] > rows.upper[i] && conflict_ < 0) conflict_ = i;
  }
}

const char* JointLimits::bound_source(int row, bool upper) const {
  switch (upper ? upper_source_[row] : lower_source_[row]) {
    case Source::Acceleration: return "acceleration";
    case Source::Velocity: return "velocity";
    case Source::Position: return "position";
    default: return "";
  }
}

}  // namespace wbid
