// Small urdfdom helpers shared by the ROS-free robot model (common) and the simulator's robot
// shapes (sim). Include only from .cpp files that link urdfdom.
#pragma once

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <exception>
#include <string>

namespace coop_mapping {

// URDF origin (xyz + quaternion) -> rigid transform.
inline Eigen::Isometry3d urdfPoseToEigen(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

// Parses URDF XML; nullptr and one message in *error on failure (urdfdom throws on some
// malformed input and returns null on other).
inline urdf::ModelInterfaceSharedPtr parseUrdfXml(const std::string& xml, std::string* error) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    if (error) *error = std::string("URDF parse error: ") + e.what();
    return nullptr;
  }
  if (!model && error) *error = "URDF parse error (see urdfdom message above)";
  return model;
}

}  // namespace coop_mapping
