// What the controller reports of its last solution: contact forces, active constraints.
#include "controller_workspace.hpp"

namespace wbid {

VectorXd Controller::contact_force(const std::string& name) const {
  const int i = contacts_.index(name);
  if (i < 0) throw std::invalid_argument("wbid: no active contact named '" + name + "'" + contact_names_hint());
  const Contact& c = contacts_[i];
  if (solution_->f.size() != contacts_.nf()) return VectorXd::Zero(c.net_force_dim());
  return c.net_force_map() * solution_->f.segment(contacts_.offset(i), c.force_dim());
}

std::vector<ActiveConstraint> Controller::active_constraints() const {
  std::vector<ActiveConstraint> out;
  if (!solution_->ok() || !current_) return out;
  const QpResult& result = current_->result;
  for (const auto& block : current_->formulation.inequality_blocks())
    for (int r = 0; r < block.size; ++r) {
      const int side = result.active.size() > block.start + r ? result.active[block.start + r] : 0;
      if (side == 0) continue;
      ActiveConstraint a;
      a.block = block.name();
      a.row = r;
      a.upper = side > 0;
      if (block.constraint) a.source = block.constraint->bound_source(r, a.upper);
      out.push_back(a);
    }
  return out;
}

}  // namespace wbid
