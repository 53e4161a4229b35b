// The simulated clock (/clock) at a configurable real-time factor.
#include "coop_mapping/ros/sim_clock.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_clock");
  coop_mapping::sim_ros::SimClock clock(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!clock.ok()) return 1;
  ros::spin();
  return 0;
}
