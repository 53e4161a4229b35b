// Simulated RoSi II rotating laser scanner of one slave (run it in the slave's namespace).
#include "coop_mapping/ros/sim_rosi.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rosi_sim");
  coop_mapping::sim_ros::RosiSim sim(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!sim.ok()) return 1;
  ros::spin();
  return 0;
}
