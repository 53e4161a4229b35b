// Publishes one robot's URDF as prefixed static tf.
#include "coop_mapping/ros/robot_description_publisher.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "robot_description_publisher");
  coop_mapping::RobotDescriptionPublisher publisher(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!publisher.ok()) return 1;
  ros::spin();
  return 0;
}
