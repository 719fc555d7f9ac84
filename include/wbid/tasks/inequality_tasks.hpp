#pragma once
// Inequality tasks: bands lower <= A y <= upper whose violation (the distance of A y to the band,
// squared and weighted) is the cost. Unlike a constraint they give way: at a lower priority
// (Task::priority) a band never degrades the levels above it. They need the hierarchical solve
// (Controller: any inequality task selects it, one level or more).
#include <string>
#include <vector>

#include "wbid/robot_model.hpp"
#include "wbid/tasks/task.hpp"

namespace wbid {

/// lower <= A q̈ <= upper with a constant A (rows x nv); ±inf for an absent bound.
class BandTask : public Task {
 public:
  BandTask(const RobotModel& robot, std::string name, const Eigen::Ref<const MatrixXd>& A,
           const Eigen::Ref<const VectorXd>& lower, const Eigen::Ref<const VectorXd>& upper, double weight = 1.0);
  int dim() const override { return static_cast<int>(lower_.size()); }
  bool is_inequality() const override { return true; }
  /// Throws std::invalid_argument for a size mismatch, NaN, or lower > upper.
  void set_bounds(const Eigen::Ref<const VectorXd>& lower, const Eigen::Ref<const VectorXd>& upper);
  void set_matrix(const Eigen::Ref<const MatrixXd>& A);
  const MatrixXd& matrix() const { return A_; }
  const VectorXd& lower() const { return lower_; }
  const VectorXd& upper() const { return upper_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  int nv_;
  MatrixXd A_;
  VectorXd lower_, upper_;
};

/// Joint positions kept within [q_min, q_max] at the horizon dt: q + dt q̇ + dt² q̈ / 2 in the
/// band, a band on the selected joints' q̈ (as JointLimits' position rows, but a task: below a
/// higher level it gives way instead of making the problem infeasible).
class JointRangeTask : public Task {
 public:
  /// `joints`: actuated 1-DoF joints (empty: all); bounds of their size.
  JointRangeTask(const RobotModel& robot, std::string name, const std::vector<std::string>& joints,
                 const Eigen::Ref<const VectorXd>& q_min, const Eigen::Ref<const VectorXd>& q_max,
                 double dt = 0.1, double weight = 1.0);
  int dim() const override { return static_cast<int>(q_min_.size()); }
  bool is_inequality() const override { return true; }
  void set_range(const Eigen::Ref<const VectorXd>& q_min, const Eigen::Ref<const VectorXd>& q_max);
  double dt() const { return dt_; }
  const VectorXd& q_min() const { return q_min_; }
  const VectorXd& q_max() const { return q_max_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  Eigen::VectorXi v_index_, q_index_;
  VectorXd q_min_, q_max_;
  double dt_;
};

/// The CoM's horizontal position kept inside a convex region at the horizon dt: the half-planes
/// a_iᵀ (c + dt ċ + dt² c̈ / 2)_xy <= b_i (A: k x 2, world x and y), e.g. the support polygon
/// shrunk by a margin. A band on c̈ = J_c q̈ + J̇_c q̇: at a lower priority it gives way to the
/// levels above; at a higher one it bounds what the levels below may do with the CoM.
class CoMRegionTask : public Task {
 public:
  CoMRegionTask(std::string name, const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const VectorXd>& b,
                double dt = 0.1, double weight = 1.0);
  int dim() const override { return static_cast<int>(b_.size()); }
  bool is_inequality() const override { return true; }
  /// Throws std::invalid_argument unless A is k x 2 and b of size k, finite.
  void set_region(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const VectorXd>& b);
  const MatrixXd& matrix() const { return A_; }
  const VectorXd& bounds() const { return b_; }
  double dt() const { return dt_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  MatrixXd A_;
  VectorXd b_;
  double dt_;
};

/// The capture point (divergent component of motion) ξ = c + ċ / ω kept inside a convex region
/// at the horizon dt: A (ξ + dt ξ̇)_xy <= b with ξ̇ = ċ + c̈ / ω (ω = sqrt(g / h) of the linear
/// inverted pendulum), e.g. the support polygon: while ξ is inside it the robot can stop over its
/// feet without a step. A band on c̈ = J_c q̈ + J̇_c q̇, like CoMRegionTask's.
class CapturePointRegionTask : public CoMRegionTask {
 public:
  /// Throws std::invalid_argument unless omega > 0 (1/s), dt > 0 (s), A k x 2 and b of size k.
  CapturePointRegionTask(std::string name, const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const VectorXd>& b,
                         double omega, double dt = 0.05, double weight = 1.0);
  double omega() const { return omega_; }
  void set_omega(double omega);
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  double omega_;
};

/// Throws std::invalid_argument unless lower and upper have size n, no NaN, lower <= upper.
void check_band(const std::string& owner, Eigen::Index n, const Eigen::Ref<const VectorXd>& lower,
                const Eigen::Ref<const VectorXd>& upper);

}  // namespace wbid
