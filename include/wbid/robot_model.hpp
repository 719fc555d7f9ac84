#pragma once
// RobotModel: the constant description of a robot (a Pinocchio model and what wbid derives from it).
//
// Conventions are Pinocchio's:
//   q = [p_base (world, 3), quat_base (x, y, z, w), joints (nq - 7)]          for a free-flyer,
//   v = [v_base (base LOCAL frame, 3), omega_base (LOCAL, 3), joints (nv - 6)],
// and q = joints, v = joint velocities for a fixed base. The actuated joints are all joints but
// the free-flyer: tau has na = nv - 6 entries (nv for a fixed base), in the order of v.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "wbid/fwd.hpp"

namespace pinocchio {
template <typename, int, template <typename, int> class>
struct ModelTpl;
template <typename, int>
struct JointCollectionDefaultTpl;
using Model = ModelTpl<double, 0, JointCollectionDefaultTpl>;
}  // namespace pinocchio

namespace wbid {

enum class BaseType { Fixed, FreeFlyer };

class RobotModel {
 public:
  /// Parses a URDF file. `path` may be a `package://pkg/...` URI, resolved against
  /// `package_dirs` (folders that contain `pkg`).
  static RobotModel from_urdf(const std::string& path, BaseType base = BaseType::FreeFlyer,
                              const std::vector<std::string>& package_dirs = {});
  /// Parses URDF text (e.g. a cleaned URDF shared with a simulator).
  static RobotModel from_urdf_string(const std::string& xml, BaseType base = BaseType::FreeFlyer);
  /// Parses a MuJoCo MJCF file (the file says the base: a <freejoint> on the root body is a free
  /// flyer, none a fixed base; bodies become frames; joint armature is kept). Throws
  /// std::invalid_argument for a missing or unreadable file.
  static RobotModel from_mjcf(const std::string& path);

  /// Reads the SRDF's reference configurations ("standing", "half_sitting", ...).
  void load_srdf(const std::string& path, const std::vector<std::string>& package_dirs = {});
  VectorXd reference_configuration(const std::string& name) const;
  std::vector<std::string> reference_configuration_names() const;

  /// The URDF's robot name.
  const std::string& name() const { return name_; }
  /// A hash of the kinematic structure (joint and frame names, types, sizes; not the inertias):
  /// tasks and contacts built for one model are accepted by a controller of a model with the
  /// same signature (two loads of one URDF, or a model with other masses).
  std::uint64_t signature() const { return signature_; }
  /// "'name' (nq = .., nv = ..)", for error messages.
  std::string description() const;

  int nq() const { return nq_; }
  int nv() const { return nv_; }
  /// Number of actuated joint velocities (size of tau).
  int na() const { return na_; }
  /// Offset of the actuated velocities in v: 6 for a free-flyer, 0 for a fixed base.
  int base_dofs() const { return nv_ - na_; }
  bool floating_base() const { return nv_ != na_; }
  /// Mass of the moving bodies (kg): a fixed base's root link, attached to the world, is not
  /// counted (Pinocchio's CoM and centroidal quantities leave it out too).
  double mass() const { return mass_; }
  Vector3d gravity() const { return gravity_; }

  /// Throws std::out_of_range unless 0 <= frame < number of frames.
  void check_frame(int frame) const;
  /// Frame index by name; throws std::invalid_argument naming the close matches.
  int frame_id(const std::string& name) const;
  bool has_frame(const std::string& name) const;
  std::vector<std::string> frame_names() const;
  std::string frame_name(int id) const;
  /// Names of the actuated joints' velocities, in the order of tau.
  const std::vector<std::string>& actuated_joint_names() const { return actuated_names_; }
  /// Index in tau (0..na-1) of a 1-DoF actuated joint; throws for an unknown name.
  int actuated_index(const std::string& joint_name) const;

  /// Limits of the actuated joints (size na). Missing URDF values are +-infinity.
  const VectorXd& effort_limit() const { return effort_limit_; }
  const VectorXd& velocity_limit() const { return velocity_limit_; }
  const VectorXd& lower_position_limit() const { return lower_position_; }
  const VectorXd& upper_position_limit() const { return upper_position_; }
  /// Index in q of each actuated velocity's position, or -1 where the joint has nq != nv
  /// (continuous joints): those have no position limit and no posture error.
  const Eigen::VectorXi& actuated_position_index() const { return position_index_; }

  /// Indices in v of the actuated joints between the base and a frame (a leg's joints).
  Eigen::VectorXi support_velocity_indices(int frame) const;

  VectorXd neutral_configuration() const;
  /// q ⊕ v: the configuration reached from q along the velocity v for one unit of time
  /// (Pinocchio's integrate: the base moves along the twist v expressed in its LOCAL frame).
  VectorXd integrate(RefConstVector q, RefConstVector v) const;
  /// Throws std::invalid_argument for a wrong size or non-finite entries (and a zero quaternion).
  void check_configuration(RefConstVector q) const;
  void check_velocity(RefConstVector v) const;

  const pinocchio::Model& pinocchio_model() const { return *model_; }

 private:
  explicit RobotModel(std::shared_ptr<pinocchio::Model> model);
  std::shared_ptr<pinocchio::Model> model_;
  std::string name_;
  std::uint64_t signature_ = 0;
  int nq_ = 0, nv_ = 0, na_ = 0;
  double mass_ = 0;
  Vector3d gravity_ = Vector3d::Zero();
  std::vector<std::string> actuated_names_;
  VectorXd effort_limit_, velocity_limit_, lower_position_, upper_position_;
  Eigen::VectorXi position_index_;
};

}  // namespace wbid
