// ekf_offline: EKF-SLAM over a rosbag as fast as the CPU allows (no ROS master needed).
#include <ros/time.h>

#include "coop_mapping/ros/slam_offline_cli.h"

int main(int argc, char** argv) {
  ros::Time::init();
  return coop_mapping::slam_ros::runOfflineCli(argc, argv);
}
