#include "wbid/tasks/inequality_tasks.hpp"

#include <cmath>
#include <stdexcept>

#include "wbid/robot_state.hpp"
#include "joint_selection.hpp"

namespace wbid {

void check_band(const std::string& owner, Eigen::Index n, const Eigen::Ref<const VectorXd>& lower,
                const Eigen::Ref<const VectorXd>& upper) {
  check_size((owner + " lower bound").c_str(), n, lower.size());
  check_size((owner + " upper bound").c_str(), n, upper.size());
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i])
      throw std::invalid_argument("wbid: " + owner + ": row " + std::to_string(i) + " needs lower <= upper (got " +
                                  std::to_string(lower[i]) + " and " + std::to_string(upper[i]) + ")");
}

BandTask::BandTask(const RobotModel& robot, std::string name, const Eigen::Ref<const MatrixXd>& A,
                   const Eigen::Ref<const VectorXd>& lower, const Eigen::Ref<const VectorXd>& upper, double weight)
    : Task(std::move(name), weight), nv_(robot.nv()) {
  bind_robot(robot);
  set_matrix(A);
  set_bounds(lower, upper);
}

void BandTask::set_matrix(const Eigen::Ref<const MatrixXd>& A) {
  check_size(("BandTask '" + name() + "' matrix columns").c_str(), nv_, A.cols());
  if (!A.allFinite()) throw std::invalid_argument("wbid: BandTask '" + name() + "' matrix is not finite");
  if (lower_.size() && A.rows() != lower_.size())
    check_size(("BandTask '" + name() + "' matrix rows").c_str(), lower_.size(), A.rows());
  A_ = A;
}

void BandTask::set_bounds(const Eigen::Ref<const VectorXd>& lower, const Eigen::Ref<const VectorXd>& upper) {
  check_band("BandTask '" + name() + "'", A_.rows(), lower, upper);
  lower_ = lower;
  upper_ = upper;
}

void BandTask::compute(const RobotState&, const ContactSet&, LinearRows& rows) {
  rows.resize(dim(), nv_, 0, 0);
  rows.A_qdd = A_;
  rows.lower = lower_;
  rows.upper = upper_;
}

JointRangeTask::JointRangeTask(const RobotModel& robot, std::string name, const std::vector<std::string>& joints,
                               const Eigen::Ref<const VectorXd>& q_min, const Eigen::Ref<const VectorXd>& q_max,
                               double dt, double weight)
    : Task(std::move(name), weight), dt_(dt) {
  bind_robot(robot);
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("wbid: JointRangeTask '" + this->name() + "': dt must be > 0 s");
  select_joints(robot, joints, "JointRangeTask '" + this->name() + "'", v_index_, q_index_);
  set_range(q_min, q_max);
}

void JointRangeTask::set_range(const Eigen::Ref<const VectorXd>& q_min, const Eigen::Ref<const VectorXd>& q_max) {
  check_band("JointRangeTask '" + name() + "'", v_index_.size(), q_min, q_max);
  q_min_ = q_min;
  q_max_ = q_max;
}

void JointRangeTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  const int n = dim();
  rows.resize_selection(n, LinearRows::Selection::Qdd);
  const double k = 2.0 / (dt_ * dt_);
  for (int i = 0; i < n; ++i) {
    rows.selection[i] = v_index_[i];
    const double drift = state.q()[q_index_[i]] + dt_ * state.v()[v_index_[i]];
    rows.lower[i] = k * (q_min_[i] - drift);  // ±inf stays ±inf
    rows.upper[i] = k * (q_max_[i] - drift);
  }
}

CoMRegionTask::CoMRegionTask(std::string name, const Eigen::Ref<const MatrixXd>& A,
                             const Eigen::Ref<const VectorXd>& b, double dt, double weight)
    : Task(std::move(name), weight), dt_(dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("wbid: CoMRegionTask '" + this->name() + "': dt must be > 0 s");
  set_region(A, b);
}

void CoMRegionTask::set_region(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const VectorXd>& b) {
  const std::string owner = "CoMRegionTask '" + name() + "'";
  check_size((owner + " matrix columns (x, y)").c_str(), 2, A.cols());
  check_size((owner + " bounds").c_str(), A.rows(), b.size());
  if (!A.allFinite() || !b.allFinite())
    throw std::invalid_argument("wbid: " + owner + ": the half-planes must be finite");
  A_ = A;
  b_ = b;
}

void CoMRegionTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  // a (c + dt ċ + dt²/2 (J q̈ + J̇ q̇)) <= b  ⇔  (dt²/2) a J q̈ <= b − a (c + dt ċ + dt²/2 J̇ q̇).
  const int k = dim();
  const double h = 0.5 * dt_ * dt_;
  rows.resize(k, state.robot().nv(), 0, 0);
  rows.A_qdd.noalias() = h * A_ * state.com_jacobian().topRows<2>();
  const Eigen::Vector2d drift =
      (state.com() + dt_ * state.com_velocity() + h * state.com_drift()).head<2>();
  rows.upper = b_ - A_ * drift;
  rows.lower.setConstant(-kInfinity);
}

CapturePointRegionTask::CapturePointRegionTask(std::string name, const Eigen::Ref<const MatrixXd>& A,
                                               const Eigen::Ref<const VectorXd>& b, double omega, double dt,
                                               double weight)
    : CoMRegionTask(std::move(name), A, b, dt, weight), omega_(1.0) {
  set_omega(omega);
}

void CapturePointRegionTask::set_omega(double omega) {
  if (!(omega > 0) || !std::isfinite(omega))
    throw std::invalid_argument("wbid: CapturePointRegionTask '" + name() + "': omega must be > 0 (1/s)");
  omega_ = omega;
}

void CapturePointRegionTask::compute(const RobotState& state, const ContactSet&, LinearRows& rows) {
  // a (ξ + dt (ċ + (J q̈ + J̇ q̇) / ω)) <= b, ξ = c + ċ / ω  ⇔
  // (dt / ω) a J q̈ <= b − a (c + (1 / ω + dt) ċ + (dt / ω) J̇ q̇).
  const double s = dt() / omega_;
  rows.resize(dim(), state.robot().nv(), 0, 0);
  rows.A_qdd.noalias() = s * matrix() * state.com_jacobian().topRows<2>();
  const Eigen::Vector2d drift =
      (state.com() + (1.0 / omega_ + dt()) * state.com_velocity() + s * state.com_drift()).head<2>();
  rows.upper = bounds() - matrix() * drift;
  rows.lower.setConstant(-kInfinity);
}

}  // namespace wbid
