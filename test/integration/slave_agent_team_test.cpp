// rostest node playing master1 for slave_agent (thesis 4.3.3, 5.5): sends a task list in
// lab_20x20 through the coordinator (command, FB map, OG map, Fig. 5.3) to three slaves, then
// checks that every task's range image (map ID 3) reaches the master exactly once with a
// DONE acknowledgement (position ID 1) from the slave that sent the scan. With ~kill_slave
// set, that slave's slave_agent is shut down (the XML-RPC "shutdown" of rosnode kill) after
// its first scan, and its remaining tasks must be done by the others. With ~expect_handover
// the places are such that one slave's Alg. 5.3 list holds two places in opposite directions
// while another finishes early: the idle one must get a task handed over (4.3.3), read from
// the slaves' status ("handed over N").
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>

#include "allocation_world_grid.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_mapping/sim/world.h"

using namespace coop_mapping;

namespace {

struct Master {
  std::mutex mu;
  std::map<uint32_t, std::vector<std::string>> scans;  // task -> slaves that sent a scan
  std::map<uint32_t, std::string> done_acks;
  std::map<std::string, geometry_msgs::Pose2D> positions;
  std::map<std::string, int> handed_over, received;  // from the slaves' status detail
  std::vector<std::string> bad;
};

bool killNode(const std::string& name) {
  XmlRpc::XmlRpcValue req, res, payload;
  req[0] = ros::this_node::getName();
  req[1] = name;
  if (!ros::master::execute("lookupNode", req, res, payload, false)) return false;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return false;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue args, result;
  args[0] = ros::this_node::getName();
  args[1] = std::string("killed by slave_agent_team_test");
  return client.execute("shutdown", args, result);
}

}  // namespace

TEST(SlaveAgentTeam, EveryScanReachesTheMaster) {
  ros::NodeHandle nh, pnh("~");
  std::vector<std::string> slaves;
  pnh.param("slaves", slaves, std::vector<std::string>{"slave1", "slave2", "slave3"});
  std::string strategy, kill_slave, world_name;
  pnh.param<std::string>("strategy", strategy, "distributed");
  pnh.param<std::string>("kill_slave", kill_slave, "");
  const std::string victim = kill_slave;
  pnh.param<std::string>("world", world_name, "lab_20x20");
  bool expect_handover = false;
  pnh.param("expect_handover", expect_handover, expect_handover);
  double timeout = 600.0;
  pnh.param("timeout", timeout, timeout);  // sim seconds
  // Places in the map frame (master1 starts at world (2, 2)): pairs [x, y, ...].
  std::vector<double> places;
  pnh.param("places", places, std::vector<double>{});
  ASSERT_GE(places.size(), 2u);
  ASSERT_EQ(places.size() % 2, 0u);

  std::string err;
  const auto world = sim::World::load(world_name, &err);
  ASSERT_TRUE(world.has_value()) << err;
  const auto anchor = world->startPose("master1");
  ASSERT_TRUE(anchor.has_value());

  Master m;
  CoordinatorClient client(nh, "master1", "/team1");
  client.onScan([&](const std::string& src, const ScanResult& s) {
    std::lock_guard<std::mutex> l(m.mu);
    m.scans[s.task_id].push_back(src);
    if (s.cloud.width * s.cloud.height == 0) m.bad.push_back("empty cloud from " + src);
  });
  client.onPosition([&](const std::string& src, protocol::PositionId id, const Position& p) {
    std::lock_guard<std::mutex> l(m.mu);
    if (id == protocol::PositionId::ACTUAL) m.positions[src] = p.pose;
    if (id == protocol::PositionId::MASTER_DESTINATION)
      for (const auto& t : p.tasks)
        if (t.state == Task::STATE_DONE) m.done_acks[t.id] = src;
  });
  std::vector<ros::Subscriber> status_subs;
  for (const auto& s : slaves)
    status_subs.push_back(nh.subscribe<RobotStatus>(
        "/" + s + "/status", 10, [&m, s](const RobotStatus::ConstPtr& st) {
          const auto k = st->detail.find("handed over ");
          const auto r = st->detail.find("received ");
          if (k == std::string::npos || r == std::string::npos) return;
          std::lock_guard<std::mutex> l(m.mu);
          m.handed_over[s] = std::max(m.handed_over[s], std::atoi(st->detail.c_str() + k + 12));
          m.received[s] = std::max(m.received[s], std::atoi(st->detail.c_str() + r + 9));
        }));
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Wait for every slave's actual position (they are up and localized).
  const ros::WallTime wall0 = ros::WallTime::now();
  while (ros::ok()) {
    {
      std::lock_guard<std::mutex> l(m.mu);
      if (m.positions.size() >= slaves.size()) break;
    }
    ASSERT_LT((ros::WallTime::now() - wall0).toSec(), 60.0) << "slaves never reported positions";
    ros::WallDuration(0.05).sleep();
  }

  // Task list: detection order = list order, 2 places per exploration step.
  std::vector<Task> tasks;
  std::vector<allocation::AllocTask> atasks;
  for (size_t k = 0; k < places.size() / 2; ++k) {
    Task t;
    t.id = static_cast<uint32_t>(10 + k);
    t.place.x = places[2 * k];
    t.place.y = places[2 * k + 1];
    t.group = static_cast<uint32_t>(k / 2);
    t.detection_time = ros::Time(1.0 + k);
    t.master = "master1";
    tasks.push_back(t);
    atasks.push_back({t.id, {t.place.x, t.place.y}, t.group, 1.0 + k});
  }
  if (strategy == "centralized") {
    // The master's Alg. 5.2 with the slaves' reported positions.
    std::vector<allocation::AllocSlave> as;
    {
      std::lock_guard<std::mutex> l(m.mu);
      for (const auto& s : slaves) as.push_back({s, {m.positions[s].x, m.positions[s].y}, 0.4});
    }
    allocation::AllocationParams ap;
    ap.sensor_range = 1.0;
    const auto a = allocation::allocateCentralized(atasks, as, ap);
    ASSERT_TRUE(a.ok()) << a.error;
    for (size_t i = 0; i < as.size(); ++i)
      for (uint32_t id : a.lists[i]) tasks[id - 10].assigned_slave = as[i].name;
  }
  Position command;
  command.header.frame_id = "map";
  command.tasks = tasks;
  const auto grid = allocation_test::worldGrid(*world, anchor->x, anchor->y, 0.1);
  // Bad input the sender side refuses with a reason: a NaN place, a malformed grid.
  {
    Position bad = command;
    bad.tasks.front().place.x = std::nan("");
    EXPECT_FALSE(
        client.sendPosition(slaves.front(), protocol::PositionId::SLAVE_DESTINATION, bad, &err));
    EXPECT_NE(err.find("NaN"), std::string::npos) << err;
    nav_msgs::OccupancyGrid g = grid;
    g.data.resize(g.data.size() / 2);
    EXPECT_FALSE(client.sendGrid(slaves.front(), g, &err));
    EXPECT_NE(err.find("malformed"), std::string::npos) << err;
  }
  std::vector<ros::Publisher> bogus_pubs;
  for (const auto& s : slaves)
    bogus_pubs.push_back(nh.advertise<ScanResult>("/" + s + "/rosi/scan_done", 1, true));
  for (size_t i = 0; i < slaves.size(); ++i) {
    const std::string& s = slaves[i];
    ASSERT_TRUE(client.sendPosition(s, protocol::PositionId::SLAVE_DESTINATION, command, &err))
        << err;
    ASSERT_TRUE(client.sendFeatureMap(s, FeatureMap(), &err)) << err;
    ASSERT_TRUE(client.sendGrid(s, grid, &err)) << err;
    // Bad input that reaches the node: a position id that means nothing to a slave, and a
    // RoSi result for a task it is not scanning (latched, so it arrives at once). Each is
    // one WARN line and ignored; the slave carries on.
    Position odd;
    odd.header.frame_id = "map";
    ASSERT_TRUE(client.sendPosition(s, protocol::PositionId::SCANNING, odd, &err)) << err;
    ScanResult junk;
    junk.task_id = 999;
    junk.slave = s;
    bogus_pubs[i].publish(junk);
  }

  const ros::Time t0 = ros::Time::now();
  bool killed = false;
  ros::WallTime all_in;
  while (ros::ok() && (ros::Time::now() - t0).toSec() < timeout) {
    {
      std::lock_guard<std::mutex> l(m.mu);
      if (m.scans.size() >= tasks.size() && m.done_acks.size() >= tasks.size()) {
        // Let the last statuses (2 Hz) arrive before checking them.
        if (all_in.isZero()) all_in = ros::WallTime::now();
        if ((ros::WallTime::now() - all_in).toSec() > 1.0) break;
      }
      if (!kill_slave.empty() && !killed) {
        for (const auto& kv : m.scans)
          if (!kv.second.empty() && kv.second.front() == kill_slave) killed = true;
      }
    }
    if (killed && !kill_slave.empty()) {
      ASSERT_TRUE(killNode("/" + kill_slave + "/slave_agent")) << "could not kill " << kill_slave;
      ROS_INFO("test: killed %s/slave_agent after its first scan", kill_slave.c_str());
      kill_slave.clear();
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> l(m.mu);
  EXPECT_TRUE(m.bad.empty()) << m.bad.front();
  EXPECT_EQ(m.scans.count(999), 0u) << "a bogus RoSi result was forwarded";
  EXPECT_EQ(m.done_acks.count(999), 0u) << "a bogus RoSi result was acknowledged";
  std::map<std::string, int> per_slave;
  for (const auto& t : tasks) {
    ASSERT_TRUE(m.scans.count(t.id)) << "no scan of task " << t.id << " reached the master";
    EXPECT_EQ(m.scans[t.id].size(), 1u) << "task " << t.id << " scanned more than once";
    ASSERT_TRUE(m.done_acks.count(t.id)) << "task " << t.id << " not acknowledged";
    EXPECT_EQ(m.done_acks[t.id], m.scans[t.id].front());
    ++per_slave[m.scans[t.id].front()];
  }
  if (strategy == "centralized" && !killed) {
    for (const auto& t : tasks) EXPECT_EQ(m.scans[t.id].front(), t.assigned_slave);
  }
  // Work was shared: with the kill, the killed slave did 1 task and the others the rest.
  int handovers = 0;
  for (const auto& s : slaves) {
    ROS_INFO("test: %s scanned %d places, handed over %d, received %d", s.c_str(), per_slave[s],
             m.handed_over[s], m.received[s]);
    handovers += m.handed_over[s];
  }
  ROS_INFO("test: all %zu places scanned after %.1f s (sim)", tasks.size(),
           (ros::Time::now() - t0).toSec());
  if (strategy == "centralized") {
    EXPECT_EQ(handovers, 0) << "the master's lists stand";
  }
  if (expect_handover) {
    // The Alg. 5.3 prediction gives one slave two places and the others one each; the slave
    // idle first gets the spare place of the busy one: it scans its own and the handed one,
    // unless it hands its own on in turn to a slave idle later (a chain: slave1 -> slave3 ->
    // slave2, seen in a fresh-clone run at load 18): every place it held is scanned or passed on.
    EXPECT_GE(handovers, 1) << "no idle slave got work";
    int received = 0;
    for (const auto& s : slaves) {
      received += m.received[s];
      if (m.received[s] > 0) {
        EXPECT_GE(per_slave[s] + m.handed_over[s], 1 + m.received[s]) << s;
      }
    }
    EXPECT_EQ(received, handovers);
  }
  if (!victim.empty()) {
    ASSERT_TRUE(killed) << victim << " never scanned";
    // The victim scanned once (its other places were open when it died); the live slaves
    // scanned all the rest, and each of them worked.
    EXPECT_EQ(per_slave[victim], 1);
    int others = 0;
    for (const auto& s : slaves)
      if (s != victim) {
        others += per_slave[s];
        EXPECT_GE(per_slave[s], 1) << s << " did nothing";
      }
    EXPECT_EQ(others, static_cast<int>(tasks.size()) - 1);
  } else {
    for (const auto& s : slaves) EXPECT_GE(per_slave[s], 1) << s << " did nothing";
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "slave_agent_team_test");
  return RUN_ALL_TESTS();
}
