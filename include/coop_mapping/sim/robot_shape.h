// Appearance and footprint of a robot for the simulated sensors of the OTHER robots:
// boxes and cylinders taken from the URDF visuals (body, wheels, sensor housings, the
// slave's coloured cubes of 5.3.1, the master's beacons of 5.3.2). ROS-free (urdfdom).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

/// A robot's shape in its base_link frame.
struct RobotShape {
  std::string name;                ///< URDF robot name
  std::vector<Primitive> parts;    ///< in base_link (centre/yaw relative to the robot)
  double collision_radius = 0.40;  ///< base_link collision cylinder
  Eigen::Vector2d collision_offset = Eigen::Vector2d::Zero();

  /// @brief Parses the visuals of a URDF: boxes and vertical cylinders map directly,
  /// horizontal cylinders (wheels) become boxes. Materials by URDF material name:
  /// beacon -> BEACON, cube_axle -> CUBE_AXLE, cube_head -> CUBE_HEAD, black -> ROBOT_DARK.
  static std::optional<RobotShape> fromUrdf(const std::string& xml, std::string* error);
  /// @brief Reads and parses a URDF file.
  static std::optional<RobotShape> fromUrdfFile(const std::string& path, std::string* error);

  /// @brief The parts placed at a world pose, tagged with robot_id.
  std::vector<Primitive> placed(const Pose2& pose, int robot_id) const;
  /// @brief Appends the placed parts to *out.
  void appendPlaced(const Pose2& pose, int robot_id, std::vector<Primitive>* out) const;
  /// @brief Centre of the collision disc at a world pose.
  Eigen::Vector2d collisionCentre(const Pose2& pose) const;
};

}  // namespace sim
}  // namespace coop_mapping
