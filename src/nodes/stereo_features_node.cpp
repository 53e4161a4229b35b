// stereo_features: doors, extinguishers, door corners and slaves from a master's stereo pair.
#include "coop_mapping/ros/features_stereo_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "stereo_features");
  coop_mapping::StereoFeaturesNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) return 1;
  ros::spin();
  return 0;
}
