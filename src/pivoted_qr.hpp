#pragma once
// Householder QR with column pivoting of a block of a buffer, in place and allocation-free once
// the buffer is sized (Eigen's ColPivHouseholderQR reallocates whenever the matrix's size
// changes, which an active set's does at every step).
#include <algorithm>
#include <cmath>

#include <Eigen/Householder>

#include "wbid/fwd.hpp"

namespace wbid::detail {

struct PivotedQr {
  MatrixXd a;  // capacity rows x columns: the matrix in its top-left m x n block, then its factors
  VectorXd tau;
  mutable VectorXd work;  // one column's scratch per reflector
  Eigen::VectorXi perm;   // column j of the factors is column perm[j] of the matrix
  int m = 0, n = 0, rank = 0;
  double first = 0;  // the first pivot's magnitude (the rank threshold's reference)

  /// Room for up to `rows` x `cols` (allocates only when it grows).
  void reserve(int rows, int cols) {
    if (a.rows() < rows || a.cols() < cols)
      a.resize(std::max<int>(rows, a.rows()), std::max<int>(cols, a.cols()));
    const int k = static_cast<int>(std::max(a.rows(), a.cols()));
    if (tau.size() < k) tau.resize(k), work.resize(k), perm.resize(k);
  }

  /// Factors the m x n block a = Q [R11 R12; 0 ~0] Pᵀ; rank: the pivots above `threshold` times
  /// the first one. The columns after the rank keep the reflectors applied (R12 above).
  void factor(int rows, int cols, double threshold) {
    m = rows, n = cols, rank = 0;
    const int size = std::min(m, n);
    for (int j = 0; j < n; ++j) perm[j] = j;
    first = 0;
    for (int k = 0; k < size; ++k) {
      int best = k;
      double best_norm = -1;
      for (int j = k; j < n; ++j) {  // exact norms of the remaining block (cheap at these sizes)
        const double nj = a.col(j).segment(k, m - k).squaredNorm();
        if (nj > best_norm) best_norm = nj, best = j;
      }
      best_norm = std::sqrt(best_norm);
      if (k == 0) first = best_norm;
      if (!(best_norm > threshold * first) || best_norm == 0.0) break;
      if (best != k) {
        a.col(k).head(m).swap(a.col(best).head(m));
        std::swap(perm[k], perm[best]);
      }
      reflect(k);
    }
  }
  /// Appends a column to a factorisation of full column rank (n = rank): its reflectors applied,
  /// one more of its own. False (nothing appended) when it depends on the others (below the
  /// threshold, relative to the first pivot).
  bool append(const Eigen::Ref<const VectorXd, 0, Eigen::InnerStride<>>& column, double threshold) {
    if (rank != n || n >= a.cols()) return false;
    auto col = a.col(n).head(m);
    col = column;
    for (int k = 0; k < rank; ++k)
      col.segment(k, m - k).applyHouseholderOnTheLeft(a.col(k).segment(k + 1, m - k - 1), tau[k], work.data());
    if (rank == m) return false;
    const double norm = col.segment(rank, m - rank).norm();
    if (rank == 0) first = norm;
    if (!(norm > threshold * first) || norm == 0.0) return false;
    double beta = 0;
    col.segment(rank, m - rank).makeHouseholderInPlace(tau[rank], beta);
    a(rank, rank) = beta;
    perm[n] = n;
    ++n, ++rank;
    return true;
  }
  /// Removes column j of a factorisation of full column rank (n = rank): the columns after it
  /// move left and are factored again from the originals (column(c) for their new index c) with
  /// the reflectors before j kept — a fraction of a new factorisation. False when a column
  /// turned out dependent (then factor again).
  template <typename Column>
  bool remove(int j, const Column& column, double threshold) {
    if (rank != n || j < 0 || j >= n) return false;
    --n;
    for (int c = j; c < n; ++c) {
      auto col = a.col(c).head(m);
      col = column(c);
      for (int k = 0; k < j; ++k)
        col.segment(k, m - k).applyHouseholderOnTheLeft(a.col(k).segment(k + 1, m - k - 1), tau[k], work.data());
      perm[c] = c;
    }
    rank = j;
    for (int k = j; k < n; ++k) {
      const double norm = a.col(k).segment(k, m - k).norm();
      if (!(norm > threshold * first) || norm == 0.0) return false;
      reflect(k);
    }
    return true;
  }
  /// The reflector of column k (rows k..m), applied to the columns after it; rank = k + 1.
  void reflect(int k) {
    double beta = 0;
    a.col(k).segment(k, m - k).makeHouseholderInPlace(tau[k], beta);
    a(k, k) = beta;
    if (k + 1 < n)
      a.block(k, k + 1, m - k, n - k - 1)
          .applyHouseholderOnTheLeft(a.col(k).segment(k + 1, m - k - 1), tau[k], work.data());
    rank = k + 1;
  }
  /// v ← Qᵀ v (v of size m).
  void apply_qt(Eigen::Ref<VectorXd> v) const {
    for (int k = 0; k < rank; ++k)
      v.segment(k, m - k).applyHouseholderOnTheLeft(a.col(k).segment(k + 1, m - k - 1), tau[k], work.data());
  }
  /// v ← Q v.
  void apply_q(Eigen::Ref<VectorXd> v) const {
    for (int k = rank - 1; k >= 0; --k)
      v.segment(k, m - k).applyHouseholderOnTheLeft(a.col(k).segment(k + 1, m - k - 1), tau[k], work.data());
  }
  /// R11 (rank x rank, upper triangular).
  auto r11() { return a.topLeftCorner(rank, rank).triangularView<Eigen::Upper>(); }
};

}  // namespace wbid::detail
