#include "wbid/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "controller_workspace.hpp"

namespace wbid {

using namespace detail;

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved: return "solved";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::MaxIterations: return "max_iterations";
    case SolveStatus::NumericalError: return "numerical_error";
    case SolveStatus::Relaxed: return "relaxed";
    case SolveStatus::Damping: return "damping";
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
      friction_margin_(std::make_shared<FrictionMarginTask>("friction_margin", settings.friction_margin)),
      acceleration_regularization_(std::make_shared<AccelerationRegularization>(
          robot_.nv(), "acceleration_regularization", settings.acceleration_regularization)),
      workspaces_() {
  make_solver(settings.solver);  // throws for an unknown name
  const RelaxationSettings& r = settings.relaxation;
  for (double x : {r.constraint_weight, r.contact_weight, r.damping})
    if (!std::isfinite(x) || x < 0)
      throw std::invalid_argument("wbid: relaxation weights and damping must be finite and >= 0 (got " +
                                  std::to_string(x) + ")");
  if (!std::isfinite(settings.hierarchy_tolerance) || settings.hierarchy_tolerance < 0)
    throw std::invalid_argument("wbid: hierarchy_tolerance must be finite and >= 0 (got " +
                                std::to_string(settings.hierarchy_tolerance) + ")");
  force_regularization_->set_weighting(settings.force_weighting);
  torque_limits_->set_enabled(settings.torque_limits);
  constraints_ = {torque_limits_, joint_limits_};
  tasks_ = {acceleration_regularization_, force_regularization_, friction_margin_};
  no_solution_.qdd.setZero(robot_.nv());
  no_solution_.tau.setZero(robot_.na());
}

Controller::~Controller() = default;

void Controller::set_formulation(FormulationType type) {
  settings_.formulation = type;
  retire_workspaces();
}

void Controller::set_solver(const std::string& name) {
  make_solver(name);  // throws for an unknown name
  settings_.solver = name;
  retire_workspaces();
}

void Controller::retire_workspaces() {
  // Kept, not freed: a Solution returned by an earlier step lives in its workspace.
  for (auto& ws : workspaces_) retired_.push_back(std::move(ws));
  workspaces_.clear();
  current_ = nullptr;
  solution_ = &no_solution_;
}

int Controller::contact_inequality_rows() const {
  int rows = 0;
  for (int i = 0; i < contacts_.size(); ++i) rows += contacts_[i].inequality_rows();
  return rows;
}

Controller::Workspace* Controller::find_workspace(unsigned mask, bool relaxed, bool hierarchy) {
  const int contact_rows = contact_inequality_rows();
  auto same_contacts = [&](const Workspace& ws) {
    if (static_cast<int>(ws.contacts.size()) != contacts_.size() || ws.nf != contacts_.nf()) return false;
    for (int i = 0; i < contacts_.size(); ++i)
      if (ws.contacts[i].get() != &contacts_[i]) return false;
    return true;
  };
  for (auto& ws : workspaces_)
    if (same_contacts(*ws) && ws->contact_rows == contact_rows && ws->constraints_mask == mask &&
        ws->relaxed == relaxed && ws->hierarchy == hierarchy)
      return ws.get();
  return nullptr;
}

Controller::Workspace& Controller::workspace(unsigned mask, bool relaxed, bool hierarchy) {
  if (Workspace* ws = find_workspace(mask, relaxed, hierarchy)) return *ws;
  workspaces_.push_back(std::make_unique<Workspace>(settings_.formulation, settings_.solver));
  Workspace& ws = *workspaces_.back();
  for (int i = 0; i < contacts_.size(); ++i) ws.contacts.push_back(contacts_.pointer(i));
  ws.nf = contacts_.nf();
  ws.contact_rows = contact_inequality_rows();
  ws.constraints_mask = mask;
  ws.relaxed = relaxed;
  ws.hierarchy = hierarchy;
  ws.eliminate = !relaxed && settings_.eliminate_contacts && settings_.formulation == FormulationType::Reduced &&
                 ws.elimination.setup(robot_, contacts_);
  return ws;
}

const QpProblem& Controller::qp() const {
  if (!current_) throw std::logic_error("wbid: no QP built yet");
  return current_->qp;
}

void Controller::add_task(std::shared_ptr<Task> task) {
  if (!task) throw std::invalid_argument("wbid: null task");
  if (has_task(task->name()))
    throw std::invalid_argument("wbid: a task named '" + task->name() + "' exists already");
  task->check_robot(robot_);
  if (const auto* force = dynamic_cast<const ContactForceTask*>(task.get())) {
    // Added while its contact is active; void on the ticks the contact is removed (a ramp).
    const int i = contacts_.index(force->contact());
    if (i < 0)
      throw std::invalid_argument("wbid: contact force task '" + task->name() + "': no active contact named '" +
                                  force->contact() + "'" + contact_names_hint());
    if (contacts_[i].net_force_dim() != force->force_dim())
      throw std::invalid_argument("wbid: contact force task '" + task->name() + "' has " +
                                  std::to_string(force->force_dim()) + " rows but contact '" + force->contact() +
                                  "' has a net force of size " + std::to_string(contacts_[i].net_force_dim()));
  }
  tasks_.insert(tasks_.end() - kRegularizationTasks, std::move(task));  // regularisation stays last
}

void Controller::add_task(std::shared_ptr<Task> task, int priority) {
  if (!task) throw std::invalid_argument("wbid: null task");
  Task& t = *task;
  const int before = t.priority();
  t.set_priority(priority);
  try {
    add_task(std::move(task));
  } catch (...) {
    t.set_priority(before);  // the caller still holds it
    throw;
  }
}

std::string Controller::contact_names_hint() const {
  std::string names;
  for (int i = 0; i < contacts_.size(); ++i) names += (names.empty() ? "" : ", ") + contacts_[i].name();
  return names.empty() ? " (no contact is active)" : " (active: " + names + ")";
}

std::string Controller::task_names_hint() const {
  std::string names;
  for (const auto& n : task_names()) names += (names.empty() ? "" : ", ") + n;
  return names.empty() ? " (no task)" : " (tasks: " + names + ")";
}

void Controller::remove_task(const std::string& name) {
  for (auto it = tasks_.begin(); it != tasks_.end() - kRegularizationTasks; ++it)
    if ((*it)->name() == name) {
      tasks_.erase(it);
      return;
    }
  throw std::invalid_argument("wbid: no task named '" + name + "'" + task_names_hint());
}

bool Controller::has_task(const std::string& name) const {
  for (const auto& t : tasks_)
    if (t->name() == name) return true;
  return false;
}

std::shared_ptr<Task> Controller::task(const std::string& name) const {
  for (const auto& t : tasks_)
    if (t->name() == name) return t;
  throw std::invalid_argument("wbid: no task named '" + name + "'" + task_names_hint());
}

std::vector<std::string> Controller::task_names() const {
  std::vector<std::string> names;
  for (auto it = tasks_.begin(); it != tasks_.end() - kRegularizationTasks; ++it) names.push_back((*it)->name());
  return names;
}

void Controller::add_contact(std::shared_ptr<Contact> contact) {
  if (!contact) throw std::invalid_argument("wbid: null contact");
  contact->check_robot(robot_);
  contacts_.add(contact);
  contact->reset_reference();
}

void Controller::remove_contact(const std::string& name) {
  if (!contacts_.remove(name))
    throw std::invalid_argument("wbid: no active contact named '" + name + "'" + contact_names_hint());
}

std::shared_ptr<Contact> Controller::contact(const std::string& name) const {
  auto c = contacts_.get(name);
  if (!c) throw std::invalid_argument("wbid: no active contact named '" + name + "'" + contact_names_hint());
  return c;
}

void Controller::add_constraint(std::shared_ptr<Constraint> constraint) {
  if (!constraint) throw std::invalid_argument("wbid: null constraint");
  for (const auto& c : constraints_)
    if (c == constraint || c->name() == constraint->name())
      throw std::invalid_argument("wbid: a constraint named '" + constraint->name() + "' is already in the controller");
  constraints_.push_back(std::move(constraint));
}

const Solution& Controller::step(RefConstVector q, RefConstVector v) {
  const auto t0 = Clock::now();
  update(q, v);
  const double t_update = micros(t0, Clock::now());
  Solution& sol = solve_qp();
  sol.timings.update = t_update;
  sol.timings.total = micros(t0, Clock::now());
  return sol;
}

void Controller::update(RefConstVector q, RefConstVector v) {
  updated_ = false;
  const auto t0 = Clock::now();
  state_.update(q, v);
  for (const ExternalWrench& e : external_wrenches_) {
    state_.frame_jacobian(e.frame, Axes::World, external_jacobian_);
    external_force_.noalias() = external_jacobian_.transpose() * e.wrench;
    state_.subtract_from_bias(external_force_);
  }
  update_time_ = micros(t0, Clock::now());
  updated_ = true;
}

void Controller::set_external_wrench(const std::string& frame, const Vector6d& wrench) {
  const int id = robot_.frame_id(frame);  // throws for an unknown frame
  check_finite("external wrench", wrench);
  external_jacobian_.resize(6, robot_.nv());
  external_force_.resize(robot_.nv());
  for (ExternalWrench& e : external_wrenches_)
    if (e.frame == id) {
      e.wrench = wrench;
      return;
    }
  external_wrenches_.push_back({id, wrench});
}

Vector6d Controller::external_wrench(const std::string& frame) const {
  const int id = robot_.frame_id(frame);
  for (const ExternalWrench& e : external_wrenches_)
    if (e.frame == id) return e.wrench;
  return Vector6d::Zero();
}

Solution& Controller::fail(Workspace& ws, SolveStatus status, const std::string& message) {
  Solution& sol = ws.solution;
  sol.status = status;
  sol.message = message;
  // Never hand out NaN or stale outputs as if they were valid.
  sol.qdd.setZero(robot_.nv());
  sol.tau.setZero(robot_.na());
  sol.f.setZero(contacts_.nf());
  return sol;
}

const Solution& Controller::solve() { return solve_qp(); }

Solution& Controller::solve_qp() {
  if (!updated_) throw std::logic_error("wbid: call update(q, v) (or step) before solve()");
  const auto t0 = Clock::now();
  for (int i = 0; i < contacts_.size(); ++i) contacts_[i].compute(state_);
  unsigned mask = 0;
  for (size_t i = 0; i < constraints_.size() && i < 32; ++i) mask |= unsigned(constraints_[i]->enabled()) << i;
  if (assign_levels()) {
    Solution* sol = &solve_hierarchy(mask);
    if (!sol->ok() && !input_error_ && settings_.relaxation.enabled) {
      const Timings t = sol->timings;
      sol = &solve_relaxed(mask, sol->message);
      sol->timings.build += t.build;
      sol->timings.solve += t.solve;
    }
    return finish(*sol);
  }
  Solution* sol = nullptr;
  Timings before;  // of this tick's work outside the returned solve
  before.build = micros(t0, Clock::now());
  const bool screen = settings_.screen_constraints && mask != 0;
  // On the first tick of a set of contacts both problems are built, so that a limit that binds
  // later allocates nothing. While a limit binds (it did in the last solve), no screening.
  Workspace* screened = screen ? find_workspace(0) : nullptr;
  Workspace* whole = find_workspace(mask);
  const bool warm = screened && whole;
  if (screen && (!warm || !limits_bind_)) {
    const auto t1 = Clock::now();
    if (screened_rows_.size() < constraints_.size()) screened_rows_.resize(constraints_.size());
    for (size_t i = 0; i < constraints_.size(); ++i)
      if (constraints_[i]->enabled()) constraints_[i]->compute(state_, contacts_, screened_rows_[i]);
    before.build += micros(t1, Clock::now());
    sol = &solve_in(screened ? *screened : workspace(0), no_constraints_);
    if (warm && sol->ok() && satisfies_constraints(*sol)) {
      limits_bind_ = false;
    } else {
      before.build += sol->timings.build;
      before.solve = sol->timings.solve;
      sol = nullptr;
    }
  }
  if (!sol) {  // a limit binds (or no screening)
    sol = &solve_in(whole ? *whole : workspace(mask), constraints_);
    limits_bind_ = false;
    const auto& active = current_->result.active;
    if (sol->ok())
      for (const auto& block : current_->formulation.inequality_blocks())
        if (block.constraint && active.segment(block.start, block.size).any()) limits_bind_ = true;
  }
  if (!sol->ok() && !input_error_ && settings_.relaxation.enabled) {
    before.build += sol->timings.build;
    before.solve += sol->timings.solve;
    sol = &solve_relaxed(mask, sol->message);
    limits_bind_ = true;  // the next tick solves the whole problem at once
  }
  sol->timings.build += before.build;
  sol->timings.solve += before.solve;
  return finish(*sol);
}

bool Controller::satisfies_constraints(const Solution& sol) const {
  for (size_t i = 0; i < constraints_.size(); ++i)
    if (constraints_[i]->enabled() && screened_rows_[i].max_violation(sol.qdd, sol.tau, sol.f) > 1e-9)
      return false;
  return true;
}

Solution* Controller::start_solution(Workspace& ws, double build_time) {
  Solution& sol = ws.solution;
  sol.timings = {};
  sol.timings.build = build_time;
  sol.iterations = 0;
  sol.objective = 0;
  input_error_ = false;
  if (!joint_limits_->enabled() || joint_limits_->conflicting_joint() < 0) return nullptr;
  const int j = joint_limits_->conflicting_joint();
  return &fail(ws, SolveStatus::Infeasible,
               "joint limits conflict at joint '" + robot_.actuated_joint_names()[j] + "': the " +
                   joint_limits_->bound_source(j, false) + " limit's lower bound on q̈ exceeds the " +
                   joint_limits_->bound_source(j, true) + " limit's upper bound");
}

Solution& Controller::finish(Solution& sol) {
  sol.timings.update = update_time_;
  if (sol.ok() || sol.status == SolveStatus::Relaxed) {
    for (int i = 0; i < contacts_.size(); ++i) contacts_[i].advance(sol.qdd);
    friction_margin_->remember(contacts_, sol.f);
  }
  return sol;
}

Solution& Controller::solve_in(Workspace& ws, const std::vector<std::shared_ptr<Constraint>>& constraints) {
  const auto t0 = Clock::now();
  current_ = &ws;
  solution_ = &ws.solution;
  Solution& sol = ws.solution;
  QpProblem& qp = ws.qp;
  const bool in_z =
      ws.formulation.build(state_, contacts_, tasks_, constraints, qp, ws.eliminate ? &ws.elimination : nullptr);
  const auto t1 = Clock::now();
  if (Solution* conflict = start_solution(ws, micros(t0, t1))) return *conflict;
  // A NaN or an infinity anywhere makes the sum non-finite (a vectorised sum; allFinite is not).
  input_error_ = true;
  if (!std::isfinite(qp.H.sum() + qp.g.sum() + qp.A.sum() + qp.b.sum() + qp.C.sum()))
    return fail(ws, SolveStatus::NumericalError, "the QP has non-finite entries (check task references)");
  // Entries beyond 1e15 (gains, weights or references of that size) leave the active-set
  // solvers without a meaningful answer; eiquadprog can even loop forever on them. The user's
  // numbers reach the QP through H (weights; its largest entry is on its diagonal, H being
  // positive semi-definite), g and b (references); A and C come from the model and the
  // friction cones (μ <= 1000).
  const double magnitude = std::max({max_abs(qp.H.diagonal()), max_abs(qp.g), max_abs(qp.b)});
  if (magnitude > kMaxQpEntry)
    return fail(ws, SolveStatus::NumericalError,
                "the QP is badly scaled (an entry of " + std::to_string(magnitude) +
                    "; check the gains, weights and references)");
  input_error_ = false;

  QpResult& result = ws.result;
  if (in_z) {
    ws.solve(*ws.solver, qp, ws.z_result);
    result.status = ws.z_result.status;
    result.iterations = ws.z_result.iterations;
    result.objective = ws.z_result.objective;
    result.active = ws.z_result.active;
    ws.elimination.expand(ws.z_result.y, result.y);
  } else if (ws.eliminate) {  // a near-singular leg this tick: the QP in y
    if (!ws.fallback) ws.fallback = make_solver(settings_.solver);
    ws.fallback->solve(qp, result);
  } else {
    ws.solve(*ws.solver, qp, result);
  }
  const VectorXd& x = in_z ? ws.z_result.y : result.y;  // the QP's own variables
  sol.timings.solve = micros(t1, Clock::now());
  sol.iterations = result.iterations;
  sol.objective = result.objective;
  if (result.status != QpStatus::Solved) {
    const SolveStatus status = result.status == QpStatus::Infeasible      ? SolveStatus::Infeasible
                               : result.status == QpStatus::MaxIterations ? SolveStatus::MaxIterations
                                                                          : SolveStatus::NumericalError;
    return fail(ws, status, std::string("QP ") + to_string(result.status) + " (solver " +
                                ws.solver->name() + ", " + std::to_string(qp.n()) + " variables, " +
                                std::to_string(qp.n_eq()) + " equalities, " +
                                std::to_string(qp.n_in()) + " inequalities)");
  }
  // A solver that claims success must satisfy the constraints.
  // (The equalities in y, whether the QP was in y or in z.)
  const std::string violation = check_solution(ws.formulation.equality_matrix(), ws.formulation.equality_vector(),
                                               result.y, qp, x, ws.eq_residual, ws.in_values);
  if (!violation.empty()) return fail(ws, SolveStatus::NumericalError, violation);
  ws.formulation.recover(result.y, state_, contacts_, sol.qdd, sol.tau, sol.f);
  if (!sol.tau.allFinite()) return fail(ws, SolveStatus::NumericalError, "non-finite torques");
  sol.status = SolveStatus::Solved;
  sol.message.clear();
  return sol;
}

}  // namespace wbid
