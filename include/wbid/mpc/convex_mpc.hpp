#pragma once
// ConvexMpc: the convex MPC of legged locomotion on the single-rigid-body model (MIT Cheetah's
// "Dynamic Locomotion in the MIT Cheetah 3 Through Convex Model-Predictive Control", Di Carlo et
// al. 2018), condensed into one dense QP over the feet's forces and solved by a wbid backend.
//
// State x = [Θ (roll, pitch, yaw); p; ω (world); v] (12) and the gravity as a 13th state, the
// feet's forces f (3 per foot, world) as inputs; linearised about the state's CoM p_0 (lever arms
// r_i = p_foot,i − p_0, the yaw ψ_0, I = R_z I_body R_zᵀ) and the forces about the weight:
//   Θ̇ = R_z(ψ_0)ᵀ ω,  ṗ = v,  ω̇ = I⁻¹ (Σ r_i × f_i + m g e_z × (p − p_0)),  v̇ = Σ f_i / m + g
// (the e_z term: the forces' moment about the moving CoM; a CoM offset's roll and pitch torque),
// discretized exactly for forces held over each step, x_{k+1} = e^{A dt} x_k + ∫₀^dt e^{A s} ds B u_k
// (A⁵ = 0: finite sums). Condensed, X = A_qp x_0 + B_qp U, and
//   min Σ_k ‖x_{k+1} − x_ref,k+1‖²_Q + Σ_k w_f ‖u_k‖²   s.t. each foot's force in its friction
//   pyramid, 0 <= f_z <= f_max while in contact, f = 0 in the air.
#include <memory>
#include <string>
#include <vector>

#include "wbid/fwd.hpp"
#include "wbid/solvers/qp_solver.hpp"

namespace wbid {

struct ConvexMpcSettings {
  int horizon = 10;            // steps
  double dt = 0.03;            // s per step
  double mass = 1.0;           // kg
  Matrix3d inertia = Matrix3d::Identity();  // body frame, about the CoM (kg m²)
  double mu = 0.6;             // friction coefficient (a pyramid inside the cone: |f_x|, |f_y| <= μ f_z)
  double max_normal_force = 1e3;   // N per foot
  /// Weights of [Θ; p; ω; v] (12) in the state cost.
  Eigen::Matrix<double, 12, 1> state_weights = Eigen::Matrix<double, 12, 1>::Ones();
  double force_weight = 1e-6;  // on every force component (N⁻²)
  double gravity = 9.81;
  std::string solver = "daqp";
};

class ConvexMpc {
 public:
  using State = Eigen::Matrix<double, 12, 1>;
  /// Throws std::invalid_argument for n_feet < 1, a horizon < 1, dt, mass, μ or f_max <= 0, a
  /// non-positive-definite inertia, negative weights or an unknown solver.
  ConvexMpc(int n_feet, const ConvexMpcSettings& settings);
  ConvexMpc(const ConvexMpc&) = delete;  // it owns its backends
  ConvexMpc& operator=(const ConvexMpc&) = delete;

  /// Solves from the state `x0` for the reference `x_ref` (12 x horizon: the states at steps
  /// 1 .. N), the contact schedule `contacts` (horizon x n_feet, 1 in contact) and the feet's
  /// world positions `feet` (3 x n_feet, held over the horizon). Returns whether the QP was
  /// solved; forces() then holds the plan. Throws std::invalid_argument for wrong sizes or
  /// non-finite inputs. No heap allocation after the first call with each number of
  /// (step, foot) pairs in contact.
  bool solve(const State& x0, const Eigen::Ref<const MatrixXd>& x_ref, const Eigen::Ref<const MatrixXd>& contacts,
             const Eigen::Ref<const MatrixXd>& feet);

  /// The planned forces (3 n_feet x horizon, world): column k is step k's; column 0 is what to
  /// apply now.
  const MatrixXd& forces() const { return forces_; }
  /// The states the plan predicts (12 x horizon: steps 1 .. N).
  const MatrixXd& predicted_states() const { return predicted_; }
  /// The condensed QP of the last solve over every force (for an independent check): a foot in
  /// the air at a step has its forces decoupled (a unit block of H, g = 0) and its rows void. The
  /// backend solves the same QP reduced to the forces of the feet in contact.
  const QpProblem& qp() const { return qp_; }
  /// The backend's result on the reduced QP (y: the forces of the feet in contact, step by step).
  const QpResult& result() const { return *result_; }
  const ConvexMpcSettings& settings() const { return settings_; }
  int n_feet() const { return n_feet_; }
  /// Build and solve times of the last solve (µs).
  double build_time() const { return build_time_; }
  double solve_time() const { return solve_time_; }

 private:
  void build(const State& x0, const Eigen::Ref<const MatrixXd>& x_ref, const Eigen::Ref<const MatrixXd>& contacts,
             const Eigen::Ref<const MatrixXd>& feet);

  int n_feet_;
  ConvexMpcSettings settings_;
  // The QP reduced to the forces of the feet in contact, one per number of in-contact
  // foot-steps (made at its first use: a periodic gait has a few), with its own backend.
  struct Reduced {
    QpProblem qp;
    std::unique_ptr<QpSolver> solver;
    QpResult result;
  };
  Reduced& reduced(int n_down);

  std::vector<std::unique_ptr<Reduced>> reduced_;
  Eigen::VectorXi down_;  // the reduced QP's variables: their index among all forces
  VectorXd y_;            // every force of the plan (3 n_feet N)
  QpProblem qp_;
  const QpResult* result_ = nullptr;
  MatrixXd Ad_, Bd_;      // 13 x 13, (13 x 3 n_feet) x N (one block per step)
  MatrixXd Ac_, Phi_, power_, term_, Bc_;  // the continuous model, its discretization's terms
  MatrixXd Aqp_, Bqp_;    // 13 N x 13, 13 N x 3 n_feet N
  MatrixXd P_, PA_, W_;   // the cost-to-go P_l (13 x 13), P_l A, P_l B_l (13 x 3 n_feet)
  VectorXd q_, s_, As_;   // the state weights (13), s_l, Aᵀ s_{l+1}
  VectorXd x0e_, xref_, r_;   // 13, 13 N, 13 N
  MatrixXd forces_, predicted_;
  double build_time_ = 0, solve_time_ = 0;
};

}  // namespace wbid
