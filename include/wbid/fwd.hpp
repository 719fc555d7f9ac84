#pragma once
// Common types of wbid. Public headers depend on Eigen only: Pinocchio stays in the sources.
#include <Eigen/Core>
#include <limits>

namespace wbid {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using RefConstVector = const Eigen::Ref<const Eigen::VectorXd>&;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class RobotModel;
class RobotState;
class Contact;
class Task;

}  // namespace wbid
