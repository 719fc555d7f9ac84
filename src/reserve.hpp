#pragma once
// Scratch buffers that grow and never shrink: sized once, they allocate nothing afterwards.
#include <algorithm>

#include "wbid/fwd.hpp"

namespace wbid::detail {

/// Grows a scratch matrix to at least `rows` x `cols` (allocates only when it grows).
inline void reserve(MatrixXd& m, int rows, int cols) {
  if (m.rows() < rows || m.cols() != cols) m.resize(std::max<int>(rows, m.rows()), cols);
}
inline void reserve(VectorXd& v, int rows) {
  if (v.size() < rows) v.resize(rows);
}

}  // namespace wbid::detail
