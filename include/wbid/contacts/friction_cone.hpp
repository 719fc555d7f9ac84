#pragma once
// Linearised friction cone ‖f_t‖ <= μ f_n around a unit normal n, as a pyramid of k >= 4 facets
//   (cos θ_j t1 + sin θ_j t2 − μ' n) · f <= 0,  θ_j = 2π j / k,
// with μ' = μ for the outer pyramid (facets tangent to the cone: allows up to μ f_n / cos(π/k))
// and μ' = μ cos(π/k) for the inner (conservative) one (its edges lie on the cone).
#include "wbid/fwd.hpp"

namespace wbid {

enum class ConeApproximation { Inner, Outer };

struct FrictionCone {
  double mu = 0.7;
  int facets = 4;
  ConeApproximation approximation = ConeApproximation::Inner;

  void validate() const;
  /// Writes the k x 3 facet rows for the normal n (rows · f <= 0).
  void facet_rows(const Vector3d& normal, Eigen::Ref<MatrixXd> rows) const;
};

/// Two unit tangents completing n to a right-handed basis (t1, t2, n).
void tangent_basis(const Vector3d& n, Vector3d& t1, Vector3d& t2);

}  // namespace wbid
