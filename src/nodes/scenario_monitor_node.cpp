// Referee of the two-master / n-slave scenario: progress, completion, summary and pictures.
#include "coop_mapping/ros/scenario_monitor.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "scenario_monitor");
  coop_mapping::ScenarioMonitor monitor(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!monitor.ok()) return 1;
  ros::spin();
  return monitor.exitCode();
}
