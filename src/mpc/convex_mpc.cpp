#include "wbid/mpc/convex_mpc.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

namespace wbid {

namespace mpc_detail {  // (named: the unity build joins this file with others)
constexpr int kNx = 13;  // [Θ; p; ω; v; gravity]

double micros(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

Matrix3d skew(const Vector3d& r) {
  Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

// (A C string: solve checks every call, and a std::string argument would allocate.)
void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("wbid: ConvexMpc: ") + what);
}
}  // namespace mpc_detail

ConvexMpc::ConvexMpc(int n_feet, const ConvexMpcSettings& s) : n_feet_(n_feet), settings_(s) {
  mpc_detail::require(n_feet >= 1, "needs at least one foot");
  mpc_detail::require(s.horizon >= 1, "the horizon must be >= 1 step");
  mpc_detail::require(s.dt > 0 && std::isfinite(s.dt), "dt must be > 0 s");
  mpc_detail::require(s.mass > 0 && std::isfinite(s.mass), "the mass must be > 0 kg");
  mpc_detail::require(s.mu > 0 && std::isfinite(s.mu), "mu must be > 0");
  mpc_detail::require(s.max_normal_force > 0, "max_normal_force must be > 0 N");
  mpc_detail::require(s.force_weight >= 0 && std::isfinite(s.force_weight), "force_weight must be >= 0");
  mpc_detail::require(s.state_weights.allFinite() && (s.state_weights.array() >= 0).all(), "state weights must be >= 0");
  mpc_detail::require(s.inertia.allFinite() && (s.inertia - s.inertia.transpose()).norm() <= 1e-9 * (1 + s.inertia.norm()) &&
              Eigen::LLT<Matrix3d>(s.inertia).info() == Eigen::Success,
          "the inertia must be symmetric positive definite");
  make_solver(s.solver);  // throws for an unknown name now, not at the first solve
  const int N = s.horizon, nu = 3 * n_feet, nU = nu * N;
  Ad_ = MatrixXd::Identity(mpc_detail::kNx, mpc_detail::kNx);
  Ac_ = MatrixXd::Zero(mpc_detail::kNx, mpc_detail::kNx);
  Phi_ = Ac_;
  power_ = Ac_;
  term_ = Ac_;
  Bc_ = MatrixXd::Zero(mpc_detail::kNx, nu);
  Bd_ = MatrixXd::Zero(mpc_detail::kNx, nU);
  Aqp_ = MatrixXd::Zero(mpc_detail::kNx * N, mpc_detail::kNx);
  Bqp_ = MatrixXd::Zero(mpc_detail::kNx * N, nU);
  P_ = MatrixXd::Zero(mpc_detail::kNx, mpc_detail::kNx);
  PA_ = P_;
  W_ = MatrixXd::Zero(mpc_detail::kNx, nu);
  q_ = VectorXd::Zero(mpc_detail::kNx);
  q_.head<12>() = s.state_weights;
  s_ = VectorXd::Zero(mpc_detail::kNx);
  As_ = s_;
  x0e_ = VectorXd::Zero(mpc_detail::kNx);
  xref_ = VectorXd::Zero(mpc_detail::kNx * N);
  r_ = VectorXd::Zero(mpc_detail::kNx * N);
  forces_ = MatrixXd::Zero(nu, N);
  predicted_ = MatrixXd::Zero(12, N);
  qp_.resize(nU, 0, 5 * n_feet * N);
  reduced_.resize(n_feet * N + 1);
  down_ = Eigen::VectorXi::Zero(nU);
  y_ = VectorXd::Zero(nU);
  // Friction pyramids |f_x|, |f_y| <= μ f_z and the normal force's bounds, 5 rows per foot and
  // step (fixed: solve sets the normal force's upper bound from the contacts).
  int row = 0;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < n_feet; ++i) {
      const int col = k * nu + 3 * i;
      for (int axis = 0; axis < 2; ++axis)
        for (double sign : {1.0, -1.0}) {
          qp_.C(row, col + axis) = sign;
          qp_.C(row, col + 2) = -s.mu;
          qp_.l(row) = -kInfinity;
          qp_.u(row) = 0.0;
          ++row;
        }
      qp_.C(row, col + 2) = 1.0;
      qp_.l(row) = 0.0;
      ++row;
    }
}

void ConvexMpc::build(const State& x0, const Eigen::Ref<const MatrixXd>& x_ref, const Eigen::Ref<const MatrixXd>& contacts,
                      const Eigen::Ref<const MatrixXd>& feet) {
  const ConvexMpcSettings& s = settings_;
  const int N = s.horizon, F = n_feet_, nu = 3 * F;
  const double dt = s.dt;
  // The yaw of the state over the whole horizon (MIT's choice: the rotation of the inertia and of
  // the Euler-rate map); roll and pitch small.
  const double c = std::cos(x0(2)), sn = std::sin(x0(2));
  Matrix3d Rz;
  Rz << c, -sn, 0, sn, c, 0, 0, 0, 1;
  const Matrix3d I_inv = (Rz * s.inertia * Rz.transpose()).inverse();
  // Continuous model about the state's CoM p_0 (the linearisation point, MIT's lever arms
  // r_i = p_foot,i − p_0). The torque about the moving CoM p is Σ (p_foot,i − p) × f_i =
  // Σ r_i × f_i + (Σ f_i) × (p − p_0) ≈ Σ r_i × f_i + m g e_z × (p − p_0) (the forces near the
  // weight): without that term a CoM offset's roll / pitch torque goes unmodelled (1 cm of
  // lateral offset ≈ 15 rad/s² of roll on a 15 kg robot) and a trot in place diverged in roll.
  const Vector3d p0 = x0.segment<3>(3);
  const Matrix3d ez = mpc_detail::skew(Vector3d::UnitZ());
  Ac_.setZero();
  Ac_.block<3, 3>(0, 6) = Rz.transpose();                   // Θ̇ = R_zᵀ ω
  Ac_.block<3, 3>(3, 9).setIdentity();                      // ṗ = v
  Ac_.block<3, 3>(6, 3) = I_inv * ez * (s.mass * s.gravity);  // ω̇ += I⁻¹ m g e_z × p ...
  Ac_.block<3, 1>(6, 12) = I_inv * ez * p0 * s.mass;       // ... − I⁻¹ m g e_z × p_0 (x_13 = −g)
  Ac_(11, 12) = 1.0;                                        // v̇_z += x_13
  // Exact discretization for forces held over a step (zero-order hold): A is nilpotent (x_13 → v
  // → p → ω → Θ, A⁵ = 0), so e^{A dt} = Σ_{j<5} (A dt)^j / j! and B_d = Φ B with
  // Φ = Σ_{j<5} A^j dt^{j+1} / (j+1)!, both exact.
  Ad_.setIdentity();
  Phi_ = MatrixXd::Identity(mpc_detail::kNx, mpc_detail::kNx) * dt;  // (preallocated size: no heap)
  power_.setIdentity();
  double factor = 1.0;
  for (int j = 1; j < 5; ++j) {
    term_.noalias() = power_ * Ac_;
    power_ = term_;
    factor *= dt / j;
    Ad_ += power_ * factor;
    Phi_ += power_ * (factor * dt / (j + 1));
  }
  for (int i = 0; i < F; ++i) {  // the same forces-to-state map at every step
    Bc_.block<3, 3>(6, 3 * i) = I_inv * mpc_detail::skew(feet.col(i) - p0);
    Bc_.block<3, 3>(9, 3 * i) = Matrix3d::Identity() / s.mass;
  }
  Bd_.leftCols(nu).noalias() = Phi_ * Bc_;
  for (int k = 1; k < N; ++k) Bd_.middleCols(k * nu, nu) = Bd_.leftCols(nu);
  // Condensing: x_{k+1} = A^{k+1} x0 + Σ_{j<=k} A^{k−j} B_j u_j.
  Aqp_.topRows<mpc_detail::kNx>() = Ad_;
  for (int k = 1; k < N; ++k) Aqp_.middleRows<mpc_detail::kNx>(k * mpc_detail::kNx).noalias() = Ad_ * Aqp_.middleRows<mpc_detail::kNx>((k - 1) * mpc_detail::kNx);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j < k; ++j)
      Bqp_.block(k * mpc_detail::kNx, j * nu, mpc_detail::kNx, nu).noalias() = Ad_ * Bqp_.block((k - 1) * mpc_detail::kNx, j * nu, mpc_detail::kNx, nu);
    Bqp_.block(k * mpc_detail::kNx, k * nu, mpc_detail::kNx, nu) = Bd_.middleCols(k * nu, nu);
  }
  x0e_.head<12>() = x0;
  x0e_(12) = -s.gravity;
  for (int k = 0; k < N; ++k) {
    xref_.segment<12>(k * mpc_detail::kNx) = x_ref.col(k);
    xref_(k * mpc_detail::kNx + 12) = -s.gravity;
  }
  // Cost: ‖A_qp x0 + B_qp U − X_ref‖²_Q + w_f ‖U‖²  →  H = 2 (B_qpᵀ Q B_qp + w_f I), g = 2 B_qpᵀ Q r,
  // by backward recursions instead of dense products (B_qp is block lower triangular):
  //   P_l = Q + Aᵀ P_{l+1} A,  s_l = Q r_l + Aᵀ s_{l+1}  (P_{N−1} = Q, s_{N−1} = Q r_{N−1}),
  //   (B_qpᵀ Q B_qp)(j, l) = B_qp(l, j)ᵀ P_l B_l  (j <= l),   (B_qpᵀ Q r)_l = B_lᵀ s_l.
  constexpr int nx = mpc_detail::kNx;
  r_.noalias() = Aqp_ * x0e_;
  r_ -= xref_;
  for (int l = N - 1; l >= 0; --l) {
    if (l == N - 1) {
      P_.setZero();
      s_.setZero();
    } else {
      PA_.noalias() = P_ * Ad_;
      P_.noalias() = Ad_.transpose() * PA_;
      As_.noalias() = Ad_.transpose() * s_;
      s_ = As_;
    }
    P_.diagonal() += q_;
    s_ += q_.cwiseProduct(r_.segment(l * nx, nx));
    W_.noalias() = P_ * Bd_.middleCols(l * nu, nu);
    qp_.g.segment(l * nu, nu).noalias() = 2.0 * Bd_.middleCols(l * nu, nu).transpose() * s_;
    for (int j = 0; j <= l; ++j) {
      qp_.H.block(j * nu, l * nu, nu, nu).noalias() = 2.0 * Bqp_.block(l * nx, j * nu, nx, nu).transpose() * W_;
      if (j < l) qp_.H.block(l * nu, j * nu, nu, nu) = qp_.H.block(j * nu, l * nu, nu, nu).transpose();
    }
  }
  qp_.H.diagonal().array() += 2.0 * s.force_weight;
  // The contact schedule. A foot in the air at a step has no force: its three variables are
  // decoupled (their rows and columns of H a unit block, g = 0, so the optimum puts 0 there) and
  // its five rows made void, instead of five active rows pinning them to 0 — which cost the
  // active-set solver as many iterations (half of a trot's foot-steps are in the air).
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < F; ++i) {
      const int row = 5 * (k * F + i), col = k * nu + 3 * i;
      const bool down = contacts(k, i) > 0.5;
      for (int r = 0; r < 4; ++r) qp_.u(row + r) = down ? 0.0 : kInfinity;  // the pyramid
      qp_.l(row + 4) = down ? 0.0 : -kInfinity;
      qp_.u(row + 4) = down ? s.max_normal_force : kInfinity;
      if (down) continue;
      qp_.H.middleRows(col, 3).setZero();
      qp_.H.middleCols(col, 3).setZero();
      qp_.H.block<3, 3>(col, col).setIdentity();
      qp_.g.segment<3>(col).setZero();
    }
}

ConvexMpc::Reduced& ConvexMpc::reduced(int n_down) {
  auto& slot = reduced_[n_down];
  if (!slot) {  // the pyramids and bounds of n_down feet in contact: fixed rows
    slot = std::make_unique<Reduced>();
    QpProblem& qp = slot->qp;
    const int n = 3 * n_down;
    qp.resize(n, 0, 5 * n_down);
    for (int c = 0; c < n_down; ++c) {
      qp.C.middleRows(5 * c, 5).middleCols(3 * c, 3) = qp_.C.block<5, 3>(0, 0);
      qp.l.segment<5>(5 * c) << -kInfinity, -kInfinity, -kInfinity, -kInfinity, 0.0;
      qp.u.segment<5>(5 * c) << 0.0, 0.0, 0.0, 0.0, settings_.max_normal_force;
    }
    slot->solver = make_solver(settings_.solver);
  }
  return *slot;
}

bool ConvexMpc::solve(const State& x0, const Eigen::Ref<const MatrixXd>& x_ref, const Eigen::Ref<const MatrixXd>& contacts,
                      const Eigen::Ref<const MatrixXd>& feet) {
  const int N = settings_.horizon, F = n_feet_;
  if (x_ref.rows() != 12 || x_ref.cols() != N)
    throw std::invalid_argument("wbid: ConvexMpc: x_ref must be 12 x horizon (" + std::to_string(N) + "), got " +
                                std::to_string(x_ref.rows()) + " x " + std::to_string(x_ref.cols()));
  mpc_detail::require(contacts.rows() == N && contacts.cols() == F, "contacts must be horizon x n_feet");
  mpc_detail::require(feet.rows() == 3 && feet.cols() == F, "feet must be 3 x n_feet");
  mpc_detail::require(x0.allFinite() && x_ref.allFinite() && contacts.allFinite() && feet.allFinite(), "non-finite input");
  const auto t0 = std::chrono::steady_clock::now();
  build(x0, x_ref, contacts, feet);
  // The forces of the feet in contact: the reduced QP (a foot in the air has none; keeping its
  // variables, decoupled, tripled the solve: DAQP's factorisations are cubic in the variables).
  const int nu = 3 * F;
  int n_down = 0;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < F; ++i)
      if (contacts(k, i) > 0.5) down_(n_down++) = k * nu + 3 * i;
  Reduced& red = reduced(n_down);
  for (int a = 0; a < n_down; ++a) {
    red.qp.g.segment<3>(3 * a) = qp_.g.segment<3>(down_(a));
    for (int b = 0; b < n_down; ++b) red.qp.H.block<3, 3>(3 * a, 3 * b) = qp_.H.block<3, 3>(down_(a), down_(b));
  }
  const auto t1 = std::chrono::steady_clock::now();
  red.solver->solve(red.qp, red.result);
  const auto t2 = std::chrono::steady_clock::now();
  result_ = &red.result;
  build_time_ = mpc_detail::micros(t0, t1);
  solve_time_ = mpc_detail::micros(t1, t2);
  if (red.result.status != QpStatus::Solved) return false;
  y_.setZero();
  for (int a = 0; a < n_down; ++a) y_.segment<3>(down_(a)) = red.result.y.segment<3>(3 * a);
  for (int k = 0; k < N; ++k) forces_.col(k) = y_.segment(k * nu, nu);
  r_.noalias() = Aqp_ * x0e_;
  r_.noalias() += Bqp_ * y_;
  for (int k = 0; k < N; ++k) predicted_.col(k) = r_.segment<12>(k * mpc_detail::kNx);
  return true;
}

}  // namespace wbid
