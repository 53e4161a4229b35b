// master_explorer: frontier-based exploration of one master robot (thesis 4.3.1-4.3.2, 5.4).
#include <ros/ros.h>

#include "coop_mapping/ros/exploration_master_explorer.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "master_explorer");
  coop_mapping::exploration_ros::MasterExplorer node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) return 1;
  ros::spin();
  return 0;
}
