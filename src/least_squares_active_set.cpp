#include "least_squares_active_set.hpp"

#include <algorithm>
#include <cmath>

namespace wbid::detail {

namespace {
void grow(MatrixXd& m, int rows, int cols) {  // (never shrinks: no reallocation later)
  if (m.rows() < rows || m.cols() < cols) m.resize(std::max<int>(rows, m.rows()), std::max<int>(cols, m.cols()));
}
double bound_tolerance(double bound) { return 1e-9 * (1.0 + std::abs(bound)); }
}  // namespace

bool LeastSquaresActiveSet::solve(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                                  const Eigen::Ref<const MatrixXd>& G, const Eigen::Ref<const VectorXd>& lo,
                                  const Eigen::Ref<const VectorXd>& hi, Eigen::Ref<VectorXd> y,
                                  int max_iterations) {
  const int n = static_cast<int>(G.cols()), rows = static_cast<int>(G.rows()), me = E.rows();
  size(n, rows, me);
  // The rows binding at the start: the first working set.
  count_ = 0;
  iterations_ = 0;
  for (int i = 0; i < rows; ++i) {
    const double value = G.row(i).dot(y);
    row_norm_[i] = G.row(i).norm();
    side_[i] = 0;
    if (value > hi[i] + 1e3 * bound_tolerance(hi[i]) || value < lo[i] - 1e3 * bound_tolerance(lo[i]))
      return false;  // not a feasible start
    if (std::isfinite(hi[i]) && value >= hi[i] - bound_tolerance(hi[i]))
      side_[i] = 1;
    else if (std::isfinite(lo[i]) && value <= lo[i] + bound_tolerance(lo[i]))
      side_[i] = -1;
    if (side_[i] != 0) working_[count_++] = i;
  }
  bool refactor = true;  // (a row joining updates the factors instead)
  while (iterations_ < max_iterations) {
    ++iterations_;
    if (refactor) factor_working_set(G);
    refactor = true;
    face_step(E, e, y);
    auto p = p_.head(n);
    const double length = p.cwiseAbs().maxCoeff();
    if (length > 1e-15 * (1.0 + y.cwiseAbs().maxCoeff())) {
      // The longest step along p that keeps every other row within its bounds.
      double alpha = 1.0;
      int block = -1, block_side = 0;
      for (int i = 0; i < rows; ++i) {
        if (side_[i] != 0) continue;
        const double gp = G.row(i).dot(p);
        if (std::abs(gp) <= 1e-13 * row_norm_[i] * length) continue;  // along the row's face
        const double value = G.row(i).dot(y);
        if (gp > 0 && std::isfinite(hi[i])) {
          const double room = std::max(hi[i] - value, 0.0);
          if (room < alpha * gp) alpha = room / gp, block = i, block_side = 1;
        } else if (gp < 0 && std::isfinite(lo[i])) {
          const double room = std::min(lo[i] - value, 0.0);
          if (room > alpha * gp) alpha = room / gp, block = i, block_side = -1;
        }
      }
      y += alpha * p;
      if (block >= 0) {
        refactor = !join(G, block, block_side);
        continue;
      }
    }
    // y minimises the cost on the face: optimal when no working row pulls the wrong way.
    const int worst = worst_multiplier(E, e, y, lo, hi);
    if (worst < 0) return true;
    refactor = !leave(G, worst);
  }
  return false;
}

bool LeastSquaresActiveSet::join(const Eigen::Ref<const MatrixXd>& G, int row, int side) {
  // The factors of the working set updated for it (one column); when it (nearly) depends on the
  // working rows, a new pivoted factorisation decides which of them stays.
  const bool updated = face_.n == count_ && face_.append(G.row(row).transpose(), kRankThreshold);
  side_[row] = side;
  working_[count_++] = row;
  return updated;
}

bool LeastSquaresActiveSet::leave(const Eigen::Ref<const MatrixXd>& G, int j) {
  side_[working_[j]] = 0;
  for (int c = j; c + 1 < count_; ++c) working_[c] = working_[c + 1];
  --count_;
  // The factors without its column (the working rows are in the factors' order).
  const bool updated = face_.n == count_ + 1 &&
                       face_.remove(j, [&](int c) { return G.row(working_[c]).transpose(); }, kRankThreshold);
  return updated;
}

void LeastSquaresActiveSet::size(int n, int rows, int me) {
  if (side_.size() < rows) side_.resize(rows), working_.resize(rows), order_.resize(rows), row_norm_.resize(rows);
  face_.reserve(n, rows);
  step_.reserve(n, me);
  grow(Z_, n, n);
  grow(EZ_, me, n);
  over_.reserve(me, std::min(n, me));
  for (VectorXd* v : {&p_, &grad_, &r_, &c_, &t_, &v_})
    if (v->size() < std::max(n, me)) v->resize(std::max(n, me));
  cost_.reserve();
  last_n_ = n, last_rows_ = rows, last_me_ = me;
}

bool LeastSquaresActiveSet::solve_from_last(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                                            const Eigen::Ref<const MatrixXd>& G, const Eigen::Ref<const VectorXd>& lo,
                                            const Eigen::Ref<const VectorXd>& hi, Eigen::Ref<VectorXd> y) {
  const int n = static_cast<int>(G.cols()), rows = static_cast<int>(G.rows()), me = E.rows();
  if (n != last_n_ || rows != last_rows_ || me != last_me_) return false;
  iterations_ = 1;
  for (int i = 0; i < rows; ++i) row_norm_[i] = G.row(i).norm();
  for (int j = 0; j < count_; ++j) {  // bounds may have become infinite or equal since
    const int i = working_[j];
    if (!std::isfinite(side_[i] > 0 ? hi[i] : lo[i])) return false;
  }
  // A few updates of the guess at most: each certifies or not; the caller falls back.
  bool refactor = true;
  for (;; ++iterations_) {
    if (refactor) factor_working_set(G);
    refactor = true;
    // A point of the face, G_W y = b_W: G_Wᵀ = Q₁ R₁₁, so y = Q₁ R₁₁⁻ᵀ b_W.
    y.setZero();
    auto b = y.head(count_);
    for (int j = 0; j < count_; ++j) b[j] = side_[working_[j]] > 0 ? hi[working_[j]] : lo[working_[j]];
    face_.r11().transpose().solveInPlace(b);
    face_.apply_q(y);
    face_step(E, e, y);
    y += p_.head(n);
    // One change per update: the row pulling the wrong way the most leaves, else the row most
    // violated joins (all at once cycles).
    const int worst = worst_multiplier(E, e, y, lo, hi);
    if (worst >= 0) {
      refactor = !leave(G, worst);
    } else {
      int row = -1, row_side = 0;
      double most = 0;
      for (int i = 0; i < rows; ++i) {
        if (side_[i] != 0) continue;
        const double value = G.row(i).dot(y);
        const double over = (value - hi[i]) / bound_tolerance(hi[i]), under = (lo[i] - value) / bound_tolerance(lo[i]);
        if (over > 1 && over > most) most = over, row = i, row_side = 1;
        if (under > 1 && under > most) most = under, row = i, row_side = -1;
      }
      if (row < 0) return true;
      refactor = !join(G, row, row_side);
    }
    if (iterations_ >= kGuessUpdates) return false;
  }
}

bool LeastSquaresActiveSet::pulls_wrong(double nu, int i, const Eigen::Ref<const VectorXd>& lo,
                                        const Eigen::Ref<const VectorXd>& hi) const {
  // (an equality row, lo = hi, pulls either way)
  return lo[i] != hi[i] && nu * side_[i] * row_norm_[i] < -multiplier_scale_;
}

void LeastSquaresActiveSet::factor_working_set(const Eigen::Ref<const MatrixXd>& G) {
  const int n = static_cast<int>(G.cols());
  for (int j = 0; j < count_; ++j) face_.a.col(j).head(n) = G.row(working_[j]).transpose();
  face_.factor(n, count_, kRankThreshold);
  // Keep the working rows in the factors' order; rows dependent on the others leave it (their
  // values stay fixed by the others: a step never moves them).
  for (int j = 0; j < count_; ++j) order_[j] = working_[face_.perm[j]];
  for (int j = 0; j < count_; ++j) {
    working_[j] = order_[j];
    if (j >= face_.rank) side_[working_[j]] = 0;
  }
  count_ = face_.n = face_.rank;  // (the factors of the independent rows alone)
}

void LeastSquaresActiveSet::face_step(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                                      const Eigen::Ref<const VectorXd>& y) {
  const int n = E.cols(), me = E.rows(), d = n - face_.rank;
  auto p = p_.head(n);
  p.setZero();
  if (d == 0 || me == 0) return;
  auto r = r_.head(me);
  E.apply(y, r);
  r = e - r;
  // (E Z)ᵀ, Z = Q's last d columns (the face's directions: Q applied to d unit vectors).
  auto Z = Z_.topLeftCorner(n, d);
  auto EZ = EZ_.topLeftCorner(me, d);
  if (face_.rank == 0) {
    E.form(EZ);  // (Z = I)
  } else {
    auto v = v_.head(n);
    for (int j = 0; j < d; ++j) {
      v.setZero();
      v[face_.rank + j] = 1.0;
      face_.apply_q(v);
      Z.col(j) = v;
    }
    E.apply_to(Z, EZ);
  }
  step_.a.topLeftCorner(d, me) = EZ.transpose();
  // Minimum-norm least squares (E Z) w ≈ r: (E Z)ᵀ P = Q' R' gives E Z = P R₁ᵀ Q'₁ᵀ; w = Q'₁ t
  // with R₁ᵀ t ≈ Pᵀ r (exact when E Z's rows are independent, least squares otherwise).
  step_.factor(d, me, kRankThreshold);
  const int k = step_.rank;
  auto c = c_.head(me);
  for (int i = 0; i < me; ++i) c[i] = r[step_.perm[i]];
  auto t = t_.head(k);
  if (k == me) {
    t = c;
    step_.r11().transpose().solveInPlace(t);
  } else if (k > 0) {
    for (int j = 0; j < k; ++j) {  // R₁ᵀ (me x k, lower trapezoidal)
      over_.a.col(j).head(j).setZero();
      for (int i = j; i < me; ++i) over_.a(i, j) = step_.a(j, i);
    }
    over_.factor(me, k, kRankThreshold);
    over_.apply_qt(c);
    t.setZero();
    auto head = c.head(over_.rank);
    over_.r11().solveInPlace(head);
    for (int j = 0; j < over_.rank; ++j) t[over_.perm[j]] = head[j];
  }
  auto w = v_.head(d);
  w.setZero();
  w.head(k) = t;
  step_.apply_q(w);
  p.tail(d) = w;
  face_.apply_q(p);
}

int LeastSquaresActiveSet::worst_multiplier(const LeastSquaresCost& E, const Eigen::Ref<const VectorXd>& e,
                                            const Eigen::Ref<const VectorXd>& y, const Eigen::Ref<const VectorXd>& lo,
                                            const Eigen::Ref<const VectorXd>& hi) {
  if (count_ == 0) return -1;
  const int n = E.cols(), me = E.rows();
  // ∇ = 2 Eᵀ (E y − e) = −G_Wᵀ ν: ν = R11⁻¹ Q₁ᵀ (−∇). Optimal when ν_i side_i >= 0 for every
  // row (a row at its upper bound pushes down, at its lower bound up).
  auto r = r_.head(me);
  E.apply(y, r);
  r -= e;
  auto grad = grad_.head(n);
  E.apply_transpose(r, grad);
  grad *= -2.0;
  multiplier_scale_ = 1e-10 * (1.0 + grad.cwiseAbs().maxCoeff());
  face_.apply_qt(grad);
  auto nu = grad.head(count_);
  face_.r11().solveInPlace(nu);
  int worst = -1;
  double most = 0;
  for (int j = 0; j < count_; ++j) {
    const int i = working_[j];
    const double pull = nu[j] * side_[i] * row_norm_[i];
    if (pulls_wrong(nu[j], i, lo, hi) && pull < most) most = pull, worst = j;
  }
  return worst;
}

}  // namespace wbid::detail
