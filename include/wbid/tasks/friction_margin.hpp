#pragma once
// FrictionMarginTask: keeps the contact forces inside their friction cones by sharing the
// tangential force among the contact points in proportion to their normal forces,
//   Σ_i ‖T_i f_i − s_i Σ_j T_j f_j‖² / s_i   (forces per robot weight m g),
// with T_i = I − n_i n_iᵀ the tangential projector at point i and s_i its share of the normal
// force in the last solution (Σ s_i = 1). The cost is zero at the distribution that minimises
// the largest |f_t| / f_n among the points for a given net tangential force, so it biases no task;
// a point whose normal force goes to zero (a foot being unloaded) is given no tangential force.
// Without it, the force regularisation splits the tangential force evenly, and a foot carrying
// little weight uses a large part of its cone (on HyQ's crawl |f_t|/f_n = 0.64 where 0.16 would do).
#include <string>
#include <vector>

#include "wbid/tasks/task.hpp"

namespace wbid {

class Contact;

class FrictionMarginTask : public Task {
 public:
  FrictionMarginTask(std::string name = "friction_margin", double weight = 1.0);
  int dim() const override { return dim_; }
  void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) override;
  /// Stores the normal force of every point of the active contacts from a solution's forces f
  /// (the next compute's shares). Allocates only for a contact it has not seen before.
  void remember(const ContactSet& contacts, const Eigen::Ref<const VectorXd>& f);
  /// The shares s_i of the last compute (one per contact point, in the order of f).
  VectorXd shares() const { return shares_.head(num_points_); }

 private:
  struct Memory {
    const Contact* contact = nullptr;
    VectorXd normal_force;  // per point
  };
  const Memory* memory_of(const Contact* contact) const;
  int dim_ = 0, num_points_ = 0;
  std::vector<Memory> memory_;
  VectorXd shares_;  // capacity: grows to the most contact points seen (a switch allocates nothing)
};

}  // namespace wbid
