#include "coop_mapping/common/robot_model.h"

#include <fstream>
#include <set>
#include <sstream>

#include "coop_mapping/common/urdf_util.h"

namespace coop_mapping {
namespace {

std::string jointTypeName(int type) {
  switch (type) {
    case urdf::Joint::FIXED:
      return "fixed";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
  }
}

}  // namespace

std::optional<RobotModel> RobotModel::fromXml(const std::string& xml, std::string* error) {
  const urdf::ModelInterfaceSharedPtr model = parseUrdfXml(xml, error);
  if (!model) return std::nullopt;
  RobotModel out;
  out.name_ = model->getName();
  if (!model->getRoot()) {
    if (error) *error = "URDF has no root link";
    return std::nullopt;
  }
  out.root_ = model->getRoot()->name;
  // Deterministic order: sort joints by name.
  std::map<std::string, urdf::JointSharedPtr> sorted(model->joints_.begin(), model->joints_.end());
  for (const auto& kv : sorted) {
    const auto& j = kv.second;
    JointTransform jt;
    jt.joint = j->name;
    jt.parent = j->parent_link_name;
    jt.child = j->child_link_name;
    jt.type = jointTypeName(j->type);
    jt.transform = urdfPoseToEigen(j->parent_to_joint_origin_transform);
    jt.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    out.parent_joint_of_[jt.child] = out.joints_.size();
    out.joints_.push_back(jt);
  }
  return out;
}

std::optional<RobotModel> RobotModel::fromFile(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open URDF file '" + path + "'";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string err;
  auto model = fromXml(ss.str(), &err);
  if (!model && error) *error = path + ": " + err;
  return model;
}

std::vector<std::string> RobotModel::links() const {
  std::vector<std::string> out{root_};
  for (const auto& j : joints_) out.push_back(j.child);
  return out;
}

std::optional<Eigen::Isometry3d> RobotModel::toRoot(const std::string& link) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  std::string cur = link;
  std::set<std::string> seen;
  while (cur != root_) {
    auto it = parent_joint_of_.find(cur);
    if (it == parent_joint_of_.end() || !seen.insert(cur).second) return std::nullopt;
    const JointTransform& j = joints_[it->second];
    t = j.transform * t;
    cur = j.parent;
  }
  return t;
}

std::optional<Eigen::Isometry3d> RobotModel::mount(const std::string& link,
                                                   const std::string& reference) const {
  auto a = toRoot(link);
  if (!a) return std::nullopt;
  if (reference.empty() || reference == root_) return a;
  auto r = toRoot(reference);
  if (!r) return std::nullopt;
  return r->inverse() * (*a);
}

std::optional<double> RobotModel::wheelDistance() const {
  std::optional<double> left, right;
  for (const auto& j : joints_) {
    auto m = mount(j.child);
    if (!m) continue;
    if (j.joint.find("left_wheel") != std::string::npos) left = m->translation().y();
    if (j.joint.find("right_wheel") != std::string::npos) right = m->translation().y();
  }
  if (!left || !right) return std::nullopt;
  return std::abs(*left - *right);
}

std::optional<double> RobotModel::baseline(const std::string& left_link,
                                           const std::string& right_link) const {
  auto r = mount(right_link, left_link);
  if (!r) return std::nullopt;
  return r->translation().norm();
}

}  // namespace coop_mapping
