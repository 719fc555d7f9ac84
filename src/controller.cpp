#include "wbid/controller.hpp"

#include <chrono>
#include <stdexcept>

namespace wbid {

namespace {
using Clock = std::chrono::steady_clock;
double micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
}  // namespace

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved: return "solved";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::MaxIterations: return "max_iterations";
    case SolveStatus::NumericalError: return "numerical_error";
    default: return "not_solved";
  }
}

Controller::Controller(const RobotModel& robot, const ControllerSettings& settings)
    : robot_(robot),
      settings_(settings),
      state_(robot_),
      torque_limits_(std::make_shared<TorqueLimits>(robot_)),
      joint_limits_(std::make_shared<JointLimits>(robot_, settings.joint_limits)),
      force_regularization_(std::make_shared<ForceRegularization>("force_regularization",
                                                                  settings.force_regularization)),
      acceleration_regularization_(std::make_shared<AccelerationRegularization>(
          robot_.nv(), "acceleration_regularization", settings.acceleration_regularization)),
      formulation_(std::make_unique<Formulation>(settings.formulation)),
      solver_(make_solver(settings.solver)) {
  force_regularization_->set_weighting(settings.force_weighting);
  torque_limits_->set_enabled(settings.torque_limits);
  constraints_ = {torque_limits_, joint_limits_};
  tasks_ = {acceleration_regularization_, force_regularization_};
  solution_.qdd.setZero(robot_.nv());
  solution_.tau.setZero(robot_.na());
}

Controller::~Controller() = default;

void Controller::set_formulation(FormulationType type) {
  formulation_ = std::make_unique<Formulation>(type);
  settings_.formulation = type;
}

void Controller::set_solver(const std::string& name) {
  solver_ = make_solver(name);
  settings_.solver = name;
}

void Controller::add_task(std::shared_ptr<Task> task) {
  if (!task) throw std::invalid_argument("wbid: null task");
  if (has_task(task->name()))
    throw std::invalid_argument("wbid: a task named '" + task->name() + "' exists already");
  tasks_.insert(tasks_.end() - 2, std::move(task));  // the two regularisation tasks stay last
}

void Controller::remove_task(const std::string& name) {
  for (auto it = tasks_.begin(); it != tasks_.end() - 2; ++it)
    if ((*it)->name() == name) {
      tasks_.erase(it);
      return;
    }
  throw std::invalid_argument("wbid: no task named '" + name + "'");
}

bool Controller::has_task(const std::string& name) const { return task(name) != nullptr; }

std::shared_ptr<Task> Controller::task(const std::string& name) const {
  for (const auto& t : tasks_)
    if (t->name() == name) return t;
  return nullptr;
}

std::vector<std::string> Controller::task_names() const {
  std::vector<std::string> names;
  for (auto it = tasks_.begin(); it != tasks_.end() - 2; ++it) names.push_back((*it)->name());
  return names;
}

void Controller::add_contact(std::shared_ptr<Contact> contact) {
  if (contact) contact->reset_reference();
  contacts_.add(std::move(contact));
}

void Controller::remove_contact(const std::string& name) {
  if (!contacts_.remove(name)) throw std::invalid_argument("wbid: no active contact named '" + name + "'");
}

std::shared_ptr<Contact> Controller::contact(const std::string& name) const { return contacts_.get(name); }

void Controller::add_constraint(std::shared_ptr<Constraint> constraint) {
  if (!constraint) throw std::invalid_argument("wbid: null constraint");
  constraints_.push_back(std::move(constraint));
}

const Solution& Controller::step(RefConstVector q, RefConstVector v) {
  const auto t0 = Clock::now();
  update(q, v);
  const double t_update = micros(t0, Clock::now());
  solve();
  solution_.timings.update = t_update;
  solution_.timings.total = micros(t0, Clock::now());
  return solution_;
}

void Controller::update(RefConstVector q, RefConstVector v) {
  updated_ = false;
  const auto t0 = Clock::now();
  state_.update(q, v);
  solution_.timings = {};
  solution_.timings.update = micros(t0, Clock::now());
  updated_ = true;
}

void Controller::finish_failed(SolveStatus status, const std::string& message) {
  solution_.status = status;
  solution_.message = message;
  // Never hand out NaN or stale outputs as if they were valid.
  solution_.qdd.setZero(robot_.nv());
  solution_.tau.setZero(robot_.na());
  solution_.f.setZero(contacts_.nf());
}

const Solution& Controller::solve() {
  if (!updated_) throw std::logic_error("wbid: call update(q, v) (or step) before solve()");
  const auto t0 = Clock::now();
  for (int i = 0; i < contacts_.size(); ++i) contacts_[i].compute(state_);
  formulation_->build(state_, contacts_, tasks_, constraints_, qp_);
  const auto t1 = Clock::now();
  solution_.timings.build = micros(t0, t1);
  solution_.iterations = 0;
  solution_.objective = 0;

  if (joint_limits_->enabled() && joint_limits_->conflicting_joint() >= 0) {
    const int j = joint_limits_->conflicting_joint();
    finish_failed(SolveStatus::Infeasible,
                  "joint limits conflict at joint '" + robot_.actuated_joint_names()[j] +
                      "': the " + joint_limits_->bound_source(j, false) +
                      " limit's lower bound on q̈ exceeds the " + joint_limits_->bound_source(j, true) +
                      " limit's upper bound");
    solution_.timings.solve = 0;
    return solution_;
  }
  if (!qp_.H.allFinite() || !qp_.g.allFinite() || !qp_.A.allFinite() || !qp_.b.allFinite() ||
      !qp_.C.allFinite()) {
    finish_failed(SolveStatus::NumericalError, "the QP has non-finite entries (check task references)");
    return solution_;
  }

  solver_->solve(qp_, result_);
  const auto t2 = Clock::now();
  solution_.timings.solve = micros(t1, t2);
  solution_.iterations = result_.iterations;
  solution_.objective = result_.objective;

  if (result_.status != QpStatus::Solved) {
    const SolveStatus status = result_.status == QpStatus::Infeasible      ? SolveStatus::Infeasible
                               : result_.status == QpStatus::MaxIterations ? SolveStatus::MaxIterations
                                                                           : SolveStatus::NumericalError;
    finish_failed(status, std::string("QP ") + to_string(result_.status) + " (solver " +
                              solver_->name() + ", " + std::to_string(qp_.n()) + " variables, " +
                              std::to_string(qp_.n_eq()) + " equalities, " +
                              std::to_string(qp_.n_in()) + " inequalities)");
    return solution_;
  }
  // A solver that claims success must satisfy the constraints.
  const double eq_err = qp_.n_eq() ? (qp_.A * result_.y - qp_.b).cwiseAbs().maxCoeff() : 0.0;
  double in_err = 0.0;
  if (qp_.n_in()) {
    const VectorXd c = qp_.C * result_.y;
    in_err = std::max((qp_.l - c).maxCoeff(), (c - qp_.u).maxCoeff());
  }
  const double scale = 1.0 + (qp_.n_eq() ? qp_.b.cwiseAbs().maxCoeff() : 0.0);
  if (eq_err > 1e-6 * scale || in_err > 1e-6 * scale) {
    finish_failed(SolveStatus::NumericalError,
                  std::string("QP solution violates its constraints (equality ") +
                      std::to_string(eq_err) + ", inequality " + std::to_string(in_err) + ")");
    return solution_;
  }
  formulation_->recover(result_.y, state_, contacts_, solution_.qdd, solution_.tau, solution_.f);
  if (!solution_.tau.allFinite()) {
    finish_failed(SolveStatus::NumericalError, "non-finite torques");
    return solution_;
  }
  solution_.status = SolveStatus::Solved;
  solution_.message.clear();
  return solution_;
}

VectorXd Controller::contact_force(const std::string& name) const {
  const int i = contacts_.index(name);
  if (i < 0) throw std::invalid_argument("wbid: no active contact named '" + name + "'");
  const Contact& c = contacts_[i];
  if (solution_.f.size() != contacts_.nf()) return VectorXd::Zero(c.net_force_dim());
  return c.net_force_map() * solution_.f.segment(contacts_.offset(i), c.force_dim());
}

std::vector<ActiveConstraint> Controller::active_constraints() const {
  std::vector<ActiveConstraint> out;
  if (!solution_.ok()) return out;
  for (const auto& block : formulation_->inequality_blocks())
    for (int r = 0; r < block.size; ++r) {
      const int side = result_.active.size() > block.start + r ? result_.active[block.start + r] : 0;
      if (side == 0) continue;
      ActiveConstraint a;
      a.block = block.name;
      a.row = r;
      a.upper = side > 0;
      if (block.constraint) a.source = block.constraint->bound_source(r, a.upper);
      out.push_back(a);
    }
  return out;
}

}  // namespace wbid
