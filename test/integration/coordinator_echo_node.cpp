// coordinator_echo: a robot that only talks through the coordinator, for tests and diagnosis.
// Every position it receives is republished on `received_positions` (its own namespace) with
// header.frame_id = source; every range image on `received_scans`.
// Params: ~robot, ~coordinator_ns, ~wait_for_subscriber (s),
//   ~log_file: append "RX <source> <x>", "FAIL <destination> <seq> <reason>" and
//              "STATUS <unix time> <robot> <0|1>" (team_status changes) lines,
//   ~send_to, ~send_count, ~send_period: once ~send_to is up, send positions x = 0, 1, ...
//              (logged as "TX <x>"), then "DONE".
#include <ros/ros.h>

#include <cstdio>
#include <map>

#include "coop_mapping/ros/coordinator_client.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "coordinator_echo");
  ros::NodeHandle nh, pnh("~");
  const std::string robot = pnh.param<std::string>("robot", "slave1");
  const std::string ns = pnh.param<std::string>("coordinator_ns", "/team1");
  const std::string log_path = pnh.param<std::string>("log_file", "");
  const std::string send_to = pnh.param<std::string>("send_to", "");
  const int send_count = pnh.param("send_count", 0);
  const double send_period = pnh.param("send_period", 0.05);
  FILE* log = log_path.empty() ? nullptr : std::fopen(log_path.c_str(), "a");
  auto note = [&](const std::string& line) {
    if (!log) return;
    std::fprintf(log, "%s\n", line.c_str());
    std::fflush(log);
  };
  ros::Publisher pos = nh.advertise<coop_mapping::Position>("received_positions", 10000);
  ros::Publisher scans = nh.advertise<coop_mapping::ScanResult>("received_scans", 10);
  // Tests: do not take messages off the coordinator before the observer listens.
  const double wait = pnh.param("wait_for_subscriber", 0.0);
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(wait);
  while (ros::ok() && wait > 0 && pos.getNumSubscribers() == 0 && ros::WallTime::now() < until) {
    ros::WallDuration(0.01).sleep();
  }
  coop_mapping::CoordinatorClient client(nh, robot, ns);
  client.onPosition([&](const std::string& src, coop_mapping::protocol::PositionId,
                        const coop_mapping::Position& p) {
    coop_mapping::Position out = p;
    out.header.frame_id = src;
    pos.publish(out);
    note("RX " + src + " " + std::to_string(static_cast<long>(p.pose.x)));
  });
  client.onScan([&](const std::string&, const coop_mapping::ScanResult& s) { scans.publish(s); });
  client.onDeliveryFailed([&](const std::string& dst, uint64_t seq, const std::string& why) {
    note("FAIL " + dst + " " + std::to_string(seq) + " " + why);
  });
  std::map<std::string, bool> known;
  client.onTeamStatus([&](const coop_mapping::TeamStatus& s) {
    for (const auto& r : s.robots) {
      auto it = known.find(r.robot);
      if (it != known.end() && it->second == r.up) continue;
      known[r.robot] = r.up;
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.3f", ros::WallTime::now().toSec());
      note(std::string("STATUS ") + buf + " " + r.robot + " " + (r.up ? "1" : "0"));
    }
  });
  int sent = 0;
  ros::SteadyTimer sender;
  if (!send_to.empty() && send_count > 0) {
    sender =
        nh.createSteadyTimer(ros::WallDuration(send_period), [&](const ros::SteadyTimerEvent&) {
          if (sent >= send_count || !client.isUp(send_to)) {
            if (sent == 0) return;  // wait for the destination before the first message
          }
          if (sent >= send_count) return;
          coop_mapping::Position p;
          p.pose.x = sent;
          std::string err;
          if (client.sendPosition(send_to, coop_mapping::protocol::PositionId::ACTUAL, p, &err)) {
            note("TX " + std::to_string(sent));
            if (++sent == send_count) note("DONE");
          } else {
            note("FAIL " + send_to + " - " + err);
          }
        });
  }
  ros::spin();
  if (log) std::fclose(log);
  return 0;
}
