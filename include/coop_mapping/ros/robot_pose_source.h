// A master's pose in the map frame for master_explorer: from tf (map -> base, localization
// "tf": the EKF or the simulator's true map -> odom) or from odometry composed with the known
// start pose (localization "odom"); the laser's pose at a scan's stamp likewise.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <optional>
#include <string>

#include "coop_mapping/exploration/types.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace coop_mapping {
namespace exploration_ros {

class RobotPoseSource {
 public:
  RobotPoseSource(const std::string& robot, const std::string& map_frame,
                  const std::string& base_frame, bool use_tf,
                  const exploration::Pose2D& start_pose);
  ~RobotPoseSource();
  /// @brief The latest odometry pose (odom frame; finite).
  void setOdom(const exploration::Pose2D& odom_pose);
  /// @brief The robot's map pose now (nullopt: no transform / odometry yet, warned throttled).
  std::optional<exploration::Pose2D> pose() const;
  /// @brief The map pose of sensor frame `frame` at `stamp` (tf: the latest when none there).
  bool laserPose(const ros::Time& stamp, const std::string& frame, exploration::Pose2D* pose) const;
  /// @brief True when the map pose of `frame` at `stamp` is known (always with odometry).
  bool canTransform(const std::string& frame, const ros::Time& stamp) const;

 private:
  std::string robot_, map_frame_, base_frame_;
  bool use_tf_ = true;
  exploration::Pose2D start_pose_;
  bool have_odom_ = false;
  exploration::Pose2D odom_pose_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
};

}  // namespace exploration_ros
}  // namespace coop_mapping
