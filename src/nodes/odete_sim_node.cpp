// Simulated Odete2 driver of one robot (run it in the robot's namespace).
#include "coop_mapping/ros/sim_odete.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "odete_sim");
  coop_mapping::sim_ros::OdeteSim sim(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!sim.ok()) return 1;
  ros::spin();
  return 0;
}
