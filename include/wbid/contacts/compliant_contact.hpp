#pragma once
// CompliantContact: a point contact on soft ground (STANCE, Fahmi et al. 2019). The normal force
// follows the terrain, f_n = K ε + D ε̇, with the penetration ε propagated from the previous ticks
// instead of measured:
//   ε̈ = −n·(J q̈ + J̇ q̇),  ε_k = 2 ε_{k−1} − ε_{k−2} + dt² ε̈_k,  ε̇_k = (ε_k − ε_{k−1}) / dt,
// so f_n is affine in q̈ and the contact becomes the equality row
//   n·f + (K + D/dt) dt² n·J q̈ = (K + D/dt)(2 ε_{k−1} − ε_{k−2} − dt² n·J̇ q̇) − (D/dt) ε_{k−1},
// with the tangential motion rigid (t·(J q̈ + J̇ q̇) = 0). ε_k >= 0 is the bound
// n·f >= −(D/dt) ε_{k−1} (−(D/T) ε_{k−1} with a horizon; implied by f_n >= 0, also kept). The friction cone bounds f as for a
// rigid contact. Call order per tick: compute (by the controller), solve, advance(q̈).
//
// Preview horizon T (default dt): the law can instead be imposed at t + T, the foot's normal
// acceleration held over T (the same step with T for dt):
//   f_n = K (ε + T ε̇ + T² ε̈) + D (ε̇ + T ε̈),
// so the QP trades (K T² + D T) N of normal force per m/s² of foot acceleration instead of
// (K dt² + D dt) ≈ 0.2 N for 10 kN/m at 1 kHz. T = dt is the exact one-tick model; T → ∞ gives
// ε̈ → 0, the rigid contact: T moves the contact between the terrain's model and the rigid one.
#include "wbid/contacts/contact.hpp"

namespace wbid {

class CompliantContact : public Contact {
 public:
  /// `stiffness` K (N/m) and `damping` D (N s/m) of the ground along `normal` (world);
  /// `dt` the control period (s).
  CompliantContact(const RobotModel& robot, const std::string& frame, double stiffness,
                   double damping, double dt = 1e-3, std::string name = "", double mu = 0.7,
                   const Vector3d& normal = Vector3d::UnitZ());

  void set_stiffness(double K, double D);
  double stiffness() const { return K_; }
  double damping() const { return D_; }
  double dt() const { return dt_; }
  /// Preview horizon T >= dt of the force law (s).
  void set_horizon(double horizon);
  double horizon() const { return T_; }
  /// Sets the penetration state (ε_{k−1} = penetration, ε_{k−2} = penetration − dt · rate).
  void set_penetration(double penetration, double rate = 0.0);
  /// ε_{k−1}, and (ε_{k−1} − ε_{k−2}) / dt.
  double penetration() const { return eps1_; }
  double penetration_rate() const { return (eps1_ - eps2_) / dt_; }
  /// Normal force the model predicts for a given penetration and rate.
  double model_force(double penetration, double rate) const { return K_ * penetration + D_ * rate; }

  void compute(const RobotState& state) override;
  void advance(const Eigen::Ref<const VectorXd>& qdd) override;

 protected:
  Vector3d current_normal(const RobotState&) const override { return n_; }
  double normal_force_lower_bound() const override;

 private:
  double K_, D_, dt_, T_;
  Vector3d n_;
  double eps1_ = 0.0, eps2_ = 0.0;
  VectorXd nJ_;         // n·J of the last compute
  MatrixXd J3_;         // the rigid point Jacobian (scratch)
  double n_drift_ = 0;  // n·J̇ q̇
};

}  // namespace wbid
