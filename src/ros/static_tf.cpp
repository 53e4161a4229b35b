#include "coop_mapping/ros/static_tf.h"

#include <tf2_ros/static_transform_broadcaster.h>

#include <mutex>

namespace coop_mapping {

void sendStaticTransforms(const std::vector<geometry_msgs::TransformStamped>& transforms) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  // Never destroyed: a latched publisher torn down by static destruction after ros::shutdown
  // would be worse than one object left at exit.
  static tf2_ros::StaticTransformBroadcaster* broadcaster =
      new tf2_ros::StaticTransformBroadcaster();
  broadcaster->sendTransform(transforms);
}

}  // namespace coop_mapping
