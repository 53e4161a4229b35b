// EKF-SLAM (thesis appendix A) / localization against a feature map, one per robot namespace.
#include "coop_mapping/ros/slam_ekf_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "ekf_slam");
  coop_mapping::EkfSlamNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) return 1;
  ros::spin();
  return 0;
}
