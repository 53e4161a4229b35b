// ROS-free robot description loader (urdfdom): sensor mounts come from the URDF, never
// from constants in code (DESIGN.md). Frames are the URDF link names without any robot
// prefix; callers add "<ns>/" themselves.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {

/// One rigid transform parent -> child taken from a URDF joint (at joint position 0).
struct JointTransform {
  std::string parent;
  std::string child;
  std::string joint;
  std::string type;  ///< "fixed", "continuous", "revolute", ...
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

/// Parsed robot description with the mount of every link relative to the root link.
class RobotModel {
 public:
  /// @brief Parses URDF XML; returns std::nullopt and sets *error on failure.
  static std::optional<RobotModel> fromXml(const std::string& xml, std::string* error);
  /// @brief Reads and parses a URDF file; the error names the file.
  static std::optional<RobotModel> fromFile(const std::string& path, std::string* error);

  const std::string& name() const { return name_; }
  const std::string& rootLink() const { return root_; }
  const std::vector<JointTransform>& joints() const { return joints_; }
  std::vector<std::string> links() const;

  /// @brief Mount of `link` in the frame of `reference` (default: root link), all joints at 0.
  std::optional<Eigen::Isometry3d> mount(const std::string& link,
                                         const std::string& reference = "") const;

  /// @brief Wheel distance D (eq. A.4) from the y separation of the two drive-wheel joints
  /// (joints named "*left_wheel*" and "*right_wheel*"); nullopt when the robot has none.
  std::optional<double> wheelDistance() const;

  /// @brief Stereo baseline from the mounts of the two optical frames.
  std::optional<double> baseline(const std::string& left_link, const std::string& right_link) const;

 private:
  std::optional<Eigen::Isometry3d> toRoot(const std::string& link) const;
  std::string name_;
  std::string root_;
  std::vector<JointTransform> joints_;
  std::map<std::string, size_t> parent_joint_of_;  ///< child link -> index in joints_
};

}  // namespace coop_mapping
