// slave_agent: allocation, planning, navigation, scanning and reporting of one slave.
#include <ros/ros.h>

#include "coop_mapping/ros/slave_agent.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "slave_agent");
  coop_mapping::SlaveAgent agent(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!agent.ok()) return 1;
  ros::spin();
  return 0;
}
