// coordinator: the responder of one master team (thesis 5.2.2), e.g. in namespace /team1.
#include "coop_mapping/ros/coordinator_responder.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "coordinator");
  coop_mapping::CoordinatorResponder node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) return 1;
  ros::spin();
  return 0;
}
