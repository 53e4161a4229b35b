// map_fusion: fuses the slaves' scans and the masters' grids into the global map (6.5.4).
#include "coop_mapping/ros/fusion_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "map_fusion");
  coop_mapping::MapFusionNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  node.shutdown();
  return 0;
}
