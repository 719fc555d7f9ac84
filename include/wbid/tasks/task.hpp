#pragma once
// Task: a weighted cost weight · ‖diag(mask) (A y − b)‖² on the control variables, at a priority
// level (0 = the highest after the hard constraints; tasks of one level combine by their weights,
// a level never degrades the levels above it: Controller, HierarchySolver).
#include <cstdint>
#include <string>

#include "wbid/fwd.hpp"
#include "wbid/linear_rows.hpp"

namespace wbid {

class ContactSet;

class Task {
 public:
  Task(std::string name, double weight);
  virtual ~Task() = default;

  const std::string& name() const { return name_; }
  double weight() const { return weight_; }
  void set_weight(double weight);
  /// Strict priority: 0 is the highest; larger numbers come after (any number of levels).
  int priority() const { return priority_; }
  /// Throws std::invalid_argument for a negative priority.
  void set_priority(int priority);
  /// Its rows are bands lower <= A y <= upper whose violation is the cost (InequalityTask),
  /// not targets A y = b.
  virtual bool is_inequality() const { return false; }
  /// Number of rows.
  virtual int dim() const = 0;
  /// Fills `rows` (A, b) for the current state; masked rows are zeroed. Called once per tick.
  virtual void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) = 0;
  /// Throws std::invalid_argument when the task cannot serve `robot`: built for a model of
  /// another structure, or sized for another robot. Controller::add_task calls it.
  virtual void check_robot(const RobotModel& robot) const;

 protected:
  /// Ties the task to the structure of `robot` (see RobotModel::signature).
  void bind_robot(const RobotModel& robot);

 private:
  std::string name_;
  double weight_;
  int priority_ = 0;
  std::uint64_t robot_signature_ = 0;  // 0: any robot
  std::string robot_description_;
};

/// Per-axis gains, references and masks are vectors of the task's dimension.
void check_size(const char* what, Eigen::Index expected, Eigen::Index got);
void check_finite(const char* what, const Eigen::Ref<const VectorXd>& x);
/// Gains are finite and >= 0 (a negative gain turns the PD law into a divergent one).
void check_gain(const char* what, const Eigen::Ref<const VectorXd>& x);

}  // namespace wbid
