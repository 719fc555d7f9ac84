#pragma once
// A hierarchy level's cost rows over y = (u, s): E = [Ex N, 0; 0, diag(√w)], applied without
// forming Ex N. A level of many rows (the posture, the regularisation) over a basis N that its
// binding rows reduce to a few directions only ever needs E times those directions.
#include <algorithm>

#include "wbid/fwd.hpp"

namespace wbid::detail {

struct LeastSquaresCost {
  const MatrixXd* Ex = nullptr;      // m x nx: the level's equality rows in x
  const MatrixXd* N = nullptr;       // nx x r: x = x0 + N u (nullptr: the identity, r = nx)
  const VectorXd* sqrt_w = nullptr;  // p: √ of the inequality rows' slack weights
  int m = 0, r = 0, p = 0;

  int rows() const { return m + p; }
  int cols() const { return r + p; }

  /// Sizes the scratch for the current sizes (so that no later product allocates).
  void reserve() const {
    if (!N) return;
    grow(x_, N->rows());
    if (X_.rows() < N->rows() || X_.cols() < cols())
      X_.resize(std::max<Eigen::Index>(N->rows(), X_.rows()), std::max<Eigen::Index>(cols(), X_.cols()));
  }
  /// out = E y.
  void apply(const Eigen::Ref<const VectorXd>& y, Eigen::Ref<VectorXd> out) const {
    if (N) {
      reserve();
      auto x = x_.head(N->rows());
      x.noalias() = *N * y.head(r);
      out.head(m).noalias() = *Ex * x;
    } else {
      out.head(m).noalias() = *Ex * y.head(r);
    }
    if (p) out.tail(p) = sqrt_w->cwiseProduct(y.tail(p));
  }
  /// out = Eᵀ v.
  void apply_transpose(const Eigen::Ref<const VectorXd>& v, Eigen::Ref<VectorXd> out) const {
    if (N) {
      reserve();
      auto x = x_.head(N->rows());
      x.noalias() = Ex->transpose() * v.head(m);
      out.head(r).noalias() = N->transpose() * x;
    } else {
      out.head(r).noalias() = Ex->transpose() * v.head(m);
    }
    if (p) out.tail(p) = sqrt_w->cwiseProduct(v.tail(p));
  }
  /// out = E.
  void form(Eigen::Ref<MatrixXd> out) const {
    out.setZero();
    if (N)
      out.topLeftCorner(m, r).noalias() = *Ex * *N;
    else
      out.topLeftCorner(m, r) = *Ex;
    for (int i = 0; i < p; ++i) out(m + i, r + i) = (*sqrt_w)[i];
  }
  /// out = E Z (Z: cols() x d).
  void apply_to(const Eigen::Ref<const MatrixXd>& Z, Eigen::Ref<MatrixXd> out) const {
    const int d = static_cast<int>(Z.cols());
    if (N) {
      const int nx = static_cast<int>(N->rows());
      reserve();  // (every face's width at once: the working set's size varies within a tick)
      auto X = X_.topLeftCorner(nx, d);
      X.noalias() = *N * Z.topRows(r);
      out.topRows(m).noalias() = *Ex * X;
    } else {
      out.topRows(m).noalias() = *Ex * Z.topRows(r);
    }
    if (p) out.bottomRows(p) = sqrt_w->asDiagonal() * Z.bottomRows(p);
  }

 private:
  static void grow(VectorXd& v, Eigen::Index n) {
    if (v.size() < n) v.resize(n);
  }
  mutable VectorXd x_;  // scratch (sized once)
  mutable MatrixXd X_;
};

}  // namespace wbid::detail
