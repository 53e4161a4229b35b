// coordinator_echo: a robot that only talks through the coordinator, for tests and diagnosis.
// Every position it receives is republished on `received_positions` (its own namespace) with
// header.frame_id = source; every range image on `received_scans`. Params ~robot, ~coordinator_ns,
// ~wait_for_subscriber (s).
#include <ros/ros.h>

#include "coop_mapping/ros/coordinator_client.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "coordinator_echo");
  ros::NodeHandle nh, pnh("~");
  const std::string robot = pnh.param<std::string>("robot", "slave1");
  const std::string ns = pnh.param<std::string>("coordinator_ns", "/team1");
  ros::Publisher pos = nh.advertise<coop_mapping::Position>("received_positions", 10000);
  ros::Publisher scans = nh.advertise<coop_mapping::ScanResult>("received_scans", 10);
  // Tests: do not take messages off the coordinator before the observer listens.
  const double wait = pnh.param("wait_for_subscriber", 0.0);
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(wait);
  while (ros::ok() && wait > 0 && pos.getNumSubscribers() == 0 && ros::WallTime::now() < until) {
    ros::WallDuration(0.01).sleep();
  }
  coop_mapping::CoordinatorClient client(nh, robot, ns);
  client.onPosition([&](const std::string& src, coop_mapping::protocol::PositionId, const coop_mapping::Position& p) {
    coop_mapping::Position out = p;
    out.header.frame_id = src;
    pos.publish(out);
  });
  client.onScan([&](const std::string&, const coop_mapping::ScanResult& s) { scans.publish(s); });
  ros::spin();
  return 0;
}
