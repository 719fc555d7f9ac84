#include "wbid/robot_model.hpp"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/multibody/joint/joints.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/mjcf.hpp>
#include <pinocchio/parsers/srdf.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace wbid {
namespace {

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

/// Resolves package://pkg/rest against the package directories (a directory containing pkg).
std::string resolve_path(const std::string& path, const std::vector<std::string>& package_dirs) {
  const std::string scheme = "package://";
  if (path.rfind(scheme, 0) != 0) {
    if (!file_exists(path)) throw std::invalid_argument("wbid: file not found: '" + path + "'");
    return path;
  }
  const std::string rest = path.substr(scheme.size());
  for (const auto& dir : package_dirs) {
    const std::string candidate = dir + "/" + rest;
    if (file_exists(candidate)) return candidate;
  }
  std::string dirs;
  for (const auto& dir : package_dirs) dirs += " '" + dir + "'";
  throw std::invalid_argument("wbid: cannot resolve '" + path + "' in the package directories:" +
                              (dirs.empty() ? std::string(" (none given)") : dirs));
}

std::shared_ptr<pinocchio::Model> parse(const std::string& text, bool is_file, BaseType base) {
  auto model = std::make_shared<pinocchio::Model>();
  try {
    if (base == BaseType::FreeFlyer) {
      if (is_file)
        pinocchio::urdf::buildModel(text, pinocchio::JointModelFreeFlyer(), *model);
      else
        pinocchio::urdf::buildModelFromXML(text, pinocchio::JointModelFreeFlyer(), *model);
    } else {
      if (is_file)
        pinocchio::urdf::buildModel(text, *model);
      else
        pinocchio::urdf::buildModelFromXML(text, *model);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("wbid: cannot parse the URDF: ") + e.what());
  }
  return model;
}

/// FNV-1a over the names, types and sizes of the joints and the names and parents of the frames.
std::uint64_t structure_signature(const pinocchio::Model& m) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;  // separator
  };
  mix(std::to_string(m.nq) + "/" + std::to_string(m.nv));
  for (pinocchio::JointIndex j = 0; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j)
    mix(m.names[j] + ":" + m.joints[j].shortname() + ":" + std::to_string(m.parents[j]));
  for (const auto& f : m.frames) mix(f.name + ":" + std::to_string(f.parentJoint));
  return h;
}

/// Pinocchio skips the SRDF joints the model lacks: another robot's SRDF would load as neutral
/// postures. Require that most joints of its group states and links of its collision pairs are
/// this model's.
void check_srdf_joints(const pinocchio::Model& model, const std::string& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  const std::regex joint(R"re(<joint\s+name\s*=\s*"([^"]+)"\s+value)re");
  const std::regex link(R"re(link[12]\s*=\s*"([^"]+)")re");
  int total = 0, known = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), joint); it != std::sregex_iterator(); ++it) {
    ++total;
    known += model.existJointName((*it)[1].str());
  }
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), link); it != std::sregex_iterator(); ++it) {
    ++total;
    known += model.existFrame((*it)[1].str());
  }
  if (total > 0 && 2 * known < total)
    throw std::invalid_argument("wbid: the SRDF '" + file + "' is not this robot's: " + std::to_string(known) +
                                " of the " + std::to_string(total) + " joint and link names it uses are in the model '" +
                                model.name + "'");
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

RobotModel RobotModel::from_urdf(const std::string& path, BaseType base,
                                 const std::vector<std::string>& package_dirs) {
  return RobotModel(parse(resolve_path(path, package_dirs), true, base));
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, BaseType base) {
  return RobotModel(parse(xml, false, base));
}

RobotModel RobotModel::from_mjcf(const std::string& path) {
  if (!std::ifstream(path).good()) throw std::invalid_argument("wbid: no MJCF file '" + path + "'");
  auto model = std::make_shared<pinocchio::Model>();
  try {
    pinocchio::mjcf::buildModel(path, *model);
  } catch (const std::exception& e) {
    throw std::invalid_argument("wbid: cannot parse the MJCF '" + path + "': " + e.what());
  }
  return RobotModel(model);
}

RobotModel::RobotModel(std::shared_ptr<pinocchio::Model> model) : model_(std::move(model)) {
  const auto& m = *model_;
  nq_ = m.nq;
  nv_ = m.nv;
  const bool free_flyer = m.njoints > 1 && m.joints[1].shortname() == "JointModelFreeFlyer";
  na_ = free_flyer ? nv_ - 6 : nv_;
  const int off = nv_ - na_;
  name_ = m.name;
  mass_ = 0;
  for (pinocchio::JointIndex j = 0; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j) {
    const double mj = m.inertias[j].mass();
    if (!std::isfinite(mj) || mj < 0)
      throw std::invalid_argument("wbid: the model's body of joint '" + m.names[j] + "' has mass " +
                                  std::to_string(mj) + " (must be finite and >= 0)");
    if (j > 0) mass_ += mj;  // a fixed base's root link (joint 0, the world) does not move
  }
  // A model without mass has a singular inertia matrix: no dynamics to invert.
  if (!(mass_ > 0)) throw std::invalid_argument("wbid: the model has no mass (every <inertial> is zero or missing)");
  signature_ = structure_signature(m);
  gravity_ = m.gravity.linear();

  actuated_names_.assign(na_, "");
  position_index_.setConstant(na_, -1);
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j) {
    const int iv = m.idx_vs[j], nvj = m.nvs[j];
    if (iv < off) continue;
    for (int k = 0; k < nvj; ++k)
      actuated_names_[iv - off + k] = nvj == 1 ? m.names[j] : m.names[j] + "_" + std::to_string(k);
    if (m.nqs[j] == nvj)
      for (int k = 0; k < nvj; ++k) position_index_[iv - off + k] = m.idx_qs[j] + k;
  }
  // URDF limits; Pinocchio stores "no limit" as the largest double.
  auto finite_or = [](double x, double inf) { return std::abs(x) >= 1e300 ? inf : x; };
  effort_limit_.resize(na_);
  velocity_limit_.resize(na_);
  lower_position_.setConstant(na_, -kInfinity);
  upper_position_.setConstant(na_, kInfinity);
  for (int i = 0; i < na_; ++i) {
    effort_limit_[i] = finite_or(m.effortLimit[off + i], kInfinity);
    velocity_limit_[i] = finite_or(m.velocityLimit[off + i], kInfinity);
    // A zero effort or velocity limit in a URDF means "not given".
    if (effort_limit_[i] <= 0) effort_limit_[i] = kInfinity;
    if (velocity_limit_[i] <= 0) velocity_limit_[i] = kInfinity;
    const int iq = position_index_[i];
    if (iq >= 0 && m.lowerPositionLimit[iq] < m.upperPositionLimit[iq]) {
      lower_position_[i] = finite_or(m.lowerPositionLimit[iq], -kInfinity);
      upper_position_[i] = finite_or(m.upperPositionLimit[iq], kInfinity);
    }
  }
}

void RobotModel::load_srdf(const std::string& path, const std::vector<std::string>& package_dirs) {
  const std::string file = resolve_path(path, package_dirs);
  check_srdf_joints(*model_, file);
  try {
    pinocchio::srdf::loadReferenceConfigurations(*model_, file, false);
  } catch (const std::exception& e) {
    throw std::invalid_argument("wbid: cannot read the SRDF '" + file + "': " + e.what());
  }
}

VectorXd RobotModel::reference_configuration(const std::string& name) const {
  auto it = model_->referenceConfigurations.find(name);
  if (it == model_->referenceConfigurations.end())
    throw std::invalid_argument("wbid: unknown reference configuration '" + name +
                                "'; available: " + join_names(reference_configuration_names()) +
                                " (load an SRDF first)");
  return it->second;
}

std::vector<std::string> RobotModel::reference_configuration_names() const {
  std::vector<std::string> names;
  for (const auto& kv : model_->referenceConfigurations) names.push_back(kv.first);
  return names;
}

int RobotModel::frame_id(const std::string& name) const {
  if (model_->existFrame(name)) return static_cast<int>(model_->getFrameId(name));
  std::vector<std::string> close;
  for (const auto& f : model_->frames) {
    const auto& n = f.name;
    if (n.find(name) != std::string::npos || name.find(n) != std::string::npos) close.push_back(n);
  }
  std::string msg = "wbid: unknown frame '" + name + "'";
  if (!close.empty()) msg += "; similar frames: " + join_names(close);
  else msg += "; the model has " + std::to_string(model_->nframes) + " frames (see frame_names())";
  throw std::invalid_argument(msg);
}

std::string RobotModel::description() const {
  return "'" + name_ + "' (nq = " + std::to_string(nq_) + ", nv = " + std::to_string(nv_) + ")";
}

void RobotModel::check_frame(int frame) const {
  if (frame < 0 || frame >= model_->nframes)
    throw std::out_of_range("wbid: frame index " + std::to_string(frame) + " out of range: the model has " +
                            std::to_string(model_->nframes) + " frames (0 to " +
                            std::to_string(model_->nframes - 1) + ")");
}

bool RobotModel::has_frame(const std::string& name) const { return model_->existFrame(name); }

std::vector<std::string> RobotModel::frame_names() const {
  std::vector<std::string> names;
  for (const auto& f : model_->frames) names.push_back(f.name);
  return names;
}

std::string RobotModel::frame_name(int id) const {
  check_frame(id);
  return model_->frames[id].name;
}

int RobotModel::actuated_index(const std::string& joint_name) const {
  for (int i = 0; i < na_; ++i)
    if (actuated_names_[i] == joint_name) return i;
  throw std::invalid_argument("wbid: unknown actuated joint '" + joint_name +
                              "'; actuated joints: " + join_names(actuated_names_));
}

Eigen::VectorXi RobotModel::support_velocity_indices(int frame) const {
  check_frame(frame);
  std::vector<int> dofs;
  for (const auto j : model_->supports[model_->frames[frame].parentJoint]) {
    if (j == 0) continue;
    for (int k = 0; k < model_->nvs[j]; ++k)
      if (model_->idx_vs[j] + k >= base_dofs()) dofs.push_back(model_->idx_vs[j] + k);
  }
  return Eigen::Map<const Eigen::VectorXi>(dofs.data(), static_cast<Eigen::Index>(dofs.size()));
}

VectorXd RobotModel::neutral_configuration() const {
  return pinocchio::neutral(*model_);
}

VectorXd RobotModel::integrate(RefConstVector q, RefConstVector v) const {
  check_configuration(q);
  check_velocity(v);
  VectorXd out(nq_);
  pinocchio::integrate(*model_, q, v, out);
  return out;
}

namespace {
void check_vector(const char* what, RefConstVector x, int size) {
  if (x.size() != size)
    throw std::invalid_argument(std::string("wbid: ") + what + " has size " +
                                std::to_string(x.size()) + ", expected " + std::to_string(size));
  if (!x.allFinite())
    throw std::invalid_argument(std::string("wbid: ") + what + " has non-finite entries (NaN or inf)");
}
}  // namespace

void RobotModel::check_configuration(RefConstVector q) const {
  check_vector("configuration q", q, nq_);
  if (floating_base() && q.segment<4>(3).norm() < 1e-6)
    throw std::invalid_argument("wbid: the base quaternion q[3:7] is zero");
}
void RobotModel::check_velocity(RefConstVector v) const { check_vector("velocity v", v, nv_); }

}  // namespace wbid
