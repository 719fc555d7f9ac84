#include "wbid/tasks/cop_task.hpp"

#include <stdexcept>

#include "wbid/contacts/contact.hpp"
#include "wbid/robot_state.hpp"

namespace wbid {

CoPTask::CoPTask(std::string contact, std::string name, double weight)
    : Task(name.empty() ? "cop:" + contact : std::move(name), weight), contact_(std::move(contact)) {
  if (contact_.empty()) throw std::invalid_argument("wbid: a CoP task needs a contact name");
}

void CoPTask::set_reference(const Eigen::Vector2d& cop) {
  check_finite("CoP reference", cop);
  cop_des_ = cop;
}

void CoPTask::compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) {
  rows.resize(2, 0, 0, contacts.nf());
  rows.lower.setZero();
  rows.upper.setZero();
  const int i = contacts.index(contact_);
  if (i < 0) return;  // not in contact: its forces are no variables, the task is void
  const Contact& c = contacts[i];
  if (c.net_force_dim() != 6)
    throw std::invalid_argument("wbid: CoP task '" + name() + "' needs a surface contact; '" + contact_ +
                                "' is a point contact");
  // Local wrench = blockdiag(Rᵀ, Rᵀ) × the world-axes wrench (net_force_map f); S picks the
  // moments about cop_des_ from it.
  const Eigen::Matrix3d Rt = state.frame_rotation(c.frame_id()).transpose();
  Eigen::Matrix<double, 2, 6> W;
  W.leftCols<3>() << Rt.row(2) * -cop_des_.y(), Rt.row(2) * cop_des_.x();
  W.rightCols<3>() = Rt.topRows<2>();
  rows.A_f.middleCols(contacts.offset(i), c.force_dim()).noalias() = W * c.net_force_map();
}

}  // namespace wbid
