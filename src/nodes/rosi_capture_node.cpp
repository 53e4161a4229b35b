// RoSi range capture of a slave (thesis 6.5, 5.3.2): see coop_mapping/ros/rosi_capture.h.
#include "coop_mapping/ros/rosi_capture.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rosi_capture");
  coop_mapping::RosiCapture node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) return 1;
  ros::spin();
  return 0;
}
