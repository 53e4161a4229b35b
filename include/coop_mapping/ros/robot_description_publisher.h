// Publishes a robot's URDF tree as static tf, every frame prefixed with the robot's
// namespace ("master1/base_link" ...). Replaces robot_state_publisher, whose Debian build
// has no tf_prefix: the transforms come from the same ROS-free RobotModel the nodes use.
#pragma once

#include <ros/ros.h>

#include <string>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/common/robot_names.h"

namespace coop_mapping {

class RobotDescriptionPublisher {
 public:
  RobotDescriptionPublisher(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// @brief False when the description could not be loaded (the reason was logged).
  bool ok() const { return ok_; }

 private:
  bool ok_ = false;
};

}  // namespace coop_mapping
