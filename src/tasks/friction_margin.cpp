#include "wbid/tasks/friction_margin.hpp"

#include <algorithm>
#include <cmath>

#include "wbid/contacts/contact.hpp"
#include "wbid/robot_state.hpp"
#include "wbid/tasks/regularization_tasks.hpp"

namespace wbid {

namespace {
// Shares below this get this one: the weight 1/√s stays finite (a released foot's share is 0).
constexpr double kMinShare = 1e-3;
}  // namespace

FrictionMarginTask::FrictionMarginTask(std::string name, double weight) : Task(std::move(name), weight) {}

const FrictionMarginTask::Memory* FrictionMarginTask::memory_of(const Contact* contact) const {
  for (const auto& m : memory_)
    if (m.contact == contact) return &m;
  return nullptr;
}

void FrictionMarginTask::remember(const ContactSet& contacts, const Eigen::Ref<const VectorXd>& f) {
  if (f.size() != contacts.nf()) return;
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    auto it = std::find_if(memory_.begin(), memory_.end(), [&](const Memory& m) { return m.contact == &c; });
    if (it == memory_.end()) {
      memory_.push_back({&c, VectorXd::Zero(c.num_points())});
      it = memory_.end() - 1;
    }
    it->normal_force.resize(c.num_points());
    for (int k = 0; k < c.num_points(); ++k)
      it->normal_force[k] = c.normal().dot(f.segment<3>(contacts.offset(i) + 3 * k));
  }
}

void FrictionMarginTask::compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) {
  const int nf = contacts.nf(), np = nf / 3;
  dim_ = nf;
  rows.resize(nf, 0, 0, nf);
  rows.lower.setZero();
  rows.upper.setZero();
  num_points_ = 0;
  if (np == 0) return;
  const double F = robot_weight(state.robot());
  rows.weight_scale = 1.0 / (F * F);
  // Normal force per point: remembered, within the contact's bounds this tick; a contact not
  // seen in the last solution gets its bound's share.
  if (shares_.size() < np) shares_.resize(np);
  num_points_ = np;
  auto shares = shares_.head(np);
  for (int i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    const int k0 = contacts.offset(i) / 3, n = c.num_points();
    const double fmax = std::min(c.max_normal_force(), F) / n;
    const Memory* m = memory_of(&c);
    for (int k = 0; k < n; ++k)
      shares[k0 + k] = std::clamp(m && m->normal_force.size() == n ? m->normal_force[k] : fmax, 0.0, fmax);
  }
  const double total = shares.sum();
  if (total <= 0.0) {
    shares.setConstant(1.0 / np);
  } else {
    shares /= total;
  }
  shares = shares.cwiseMax(kMinShare);
  // Row block i, column block j: (δ_ij − s_i) T_j / √s_i.
  for (int a = 0; a < contacts.size(); ++a) {
    const Contact& ca = contacts[a];
    const Matrix3d Ta = Matrix3d::Identity() - ca.normal() * ca.normal().transpose();
    for (int k = 0; k < ca.num_points(); ++k) {
      const int j = contacts.offset(a) / 3 + k;
      for (int i = 0; i < np; ++i)
        rows.A_f.block<3, 3>(3 * i, 3 * j) = ((i == j ? 1.0 : 0.0) - shares[i]) / std::sqrt(shares[i]) * Ta;
    }
  }
}

}  // namespace wbid
