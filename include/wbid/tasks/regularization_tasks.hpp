#pragma once
// Tasks on the forces and torques: a desired contact force, torque regularisation, and the
// force regularisation fᵀ W f with W = identity, a user 3x3 matrix per contact point, or
// "minimise torques" (the cost ‖τ‖², through the torque map τ = M_j q̈ + h_j − J_jᵀ f).
#include <string>

#include "wbid/tasks/task.hpp"

namespace wbid {

/// ‖F_c − F_des‖² on one contact's net force: a force (3, world) for a point contact, a wrench
/// (6, world axes at the contact frame) for a surface contact.
class ContactForceTask : public Task {
 public:
  ContactForceTask(std::string contact, int dim, std::string name = "", double weight = 1.0);
  int dim() const override { return dim_; }
  void set_reference(const Eigen::Ref<const VectorXd>& force);
  const std::string& contact() const { return contact_; }
  int force_dim() const { return dim_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  std::string contact_;
  int dim_;
  VectorXd f_des_;
};

/// ‖τ − τ_des‖² (τ_des = 0 by default).
class TorqueTask : public Task {
 public:
  /// `na`: the robot's number of actuated joints (RobotModel::na()).
  TorqueTask(int na, std::string name = "torque", double weight = 1e-4);
  int dim() const override { return static_cast<int>(tau_des_.size()); }
  void check_robot(const RobotModel& robot) const override;
  void set_reference(const Eigen::Ref<const VectorXd>& tau);
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  VectorXd tau_des_;
};

/// ‖q̈‖² over all of v: keeps the Hessian positive definite when the tasks leave directions free.
class AccelerationRegularization : public Task {
 public:
  AccelerationRegularization(int nv, std::string name = "acceleration_regularization",
                             double weight = 1e-6);
  int dim() const override { return nv_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  int nv_;
};

enum class ForceWeighting { Identity, Matrix, MinimizeTorques };

/// The robot's weight m |g| (N; the standard gravity if the model has none): the unit in which
/// the force regularisation and the friction margin measure forces.
double robot_weight(const RobotModel& robot);

/// w ‖f / (m g)‖² (or the other weightings), with the forces in units of the robot's weight, so
/// the weight w is dimensionless and compares with the tasks' weights (accelerations in m/s²):
/// it lowers the CoM acceleration by ≈ w / (n_c g) for n_c feet sharing the weight, e.g.
/// 2.5 mm/s² at w = 0.1 on four feet. It fixes the internal forces that the tasks leave free.
class ForceRegularization : public Task {
 public:
  ForceRegularization(std::string name = "force_regularization", double weight = 1e-5);
  /// Identity: ‖f‖². MinimizeTorques: ‖τ‖² (torques per m g x 1 m). Matrix: Σ f_iᵀ W f_i over
  /// contact points.
  void set_weighting(ForceWeighting weighting);
  /// Sets a symmetric positive semi-definite W (3x3, world axes) and selects Matrix.
  void set_matrix(const Matrix3d& W);
  ForceWeighting weighting() const { return weighting_; }
  int dim() const override { return dim_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;

 private:
  ForceWeighting weighting_ = ForceWeighting::Identity;
  Matrix3d sqrtW_ = Matrix3d::Identity();
  int dim_ = 0;
};

}  // namespace wbid
