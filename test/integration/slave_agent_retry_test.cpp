// rostest node playing master1 for one slave_agent (issue 10 robustness): a task that fails
// first must be tried again later, and one that keeps failing must end, reported.
// lab_20x20, one slave (slave1). The first grid the master sends has an occupied ring around
// place B and around place C (the world itself is open there), so both are unreachable ("no
// path"); place A is reachable. The slave must do A, keep B and C (not give them up), and
// once the test sends a second grid without the ring around B (a map update), scan B; C stays
// ringed and must be given up after ~max_task_attempts attempts, the last at least
// ~retry_interval after the map update, with a FAILED acknowledgement (position ID 1) and no
// scan; the slave then reports DONE.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>

#include "allocation_world_grid.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_mapping/sim/world.h"

using namespace coop_mapping;

namespace {

struct Master {
  std::mutex mu;
  std::map<uint32_t, int> scans;  // task -> scans received
  std::map<uint32_t, ros::Time> done_at, failed_at;
  std::map<uint32_t, int> failed_acks;
  bool have_position = false;
  int retries = 0;  // from the slave's status detail ("retries N")
  uint8_t state = RobotStatus::STATE_IDLE;
};

/// Occupied ring (inner radius r0, outer r1, metres) around (cx, cy) in the map frame.
void ring(nav_msgs::OccupancyGrid* g, double cx, double cy, double r0, double r1) {
  const double res = g->info.resolution;
  for (uint32_t y = 0; y < g->info.height; ++y)
    for (uint32_t x = 0; x < g->info.width; ++x) {
      const double wx = g->info.origin.position.x + (x + 0.5) * res;
      const double wy = g->info.origin.position.y + (y + 0.5) * res;
      const double d = std::hypot(wx - cx, wy - cy);
      if (d >= r0 && d <= r1) g->data[static_cast<size_t>(y) * g->info.width + x] = 100;
    }
}

}  // namespace

TEST(SlaveAgentRetry, FailedTaskIsRetriedAndAHopelessOneEnds) {
  ros::NodeHandle nh, pnh("~");
  double timeout = 400.0;  // sim s
  pnh.param("timeout", timeout, timeout);
  int max_attempts = 3;
  double retry_interval = 30.0;
  nh.param("/slave1/slave_agent/max_task_attempts", max_attempts, max_attempts);
  nh.param("/slave1/slave_agent/retry_interval", retry_interval, retry_interval);
  ASSERT_GE(max_attempts, 2) << "the test needs a retry";

  std::string err;
  const auto world = sim::World::load("lab_20x20", &err);
  ASSERT_TRUE(world.has_value()) << err;
  const auto anchor = world->startPose("master1");
  ASSERT_TRUE(anchor.has_value());

  Master m;
  CoordinatorClient client(nh, "master1", "/team1");
  client.onScan([&](const std::string&, const ScanResult& s) {
    std::lock_guard<std::mutex> l(m.mu);
    ++m.scans[s.task_id];
  });
  client.onPosition([&](const std::string&, protocol::PositionId id, const Position& p) {
    std::lock_guard<std::mutex> l(m.mu);
    if (id == protocol::PositionId::ACTUAL) m.have_position = true;
    if (id == protocol::PositionId::MASTER_DESTINATION)
      for (const auto& t : p.tasks) {
        if (t.state == Task::STATE_DONE && !m.done_at.count(t.id))
          m.done_at[t.id] = ros::Time::now();
        if (t.state == Task::STATE_FAILED) {
          ++m.failed_acks[t.id];
          if (!m.failed_at.count(t.id)) m.failed_at[t.id] = ros::Time::now();
        }
      }
  });
  ros::Subscriber status_sub =
      nh.subscribe<RobotStatus>("/slave1/status", 10, [&m](const RobotStatus::ConstPtr& st) {
        std::lock_guard<std::mutex> l(m.mu);
        m.state = st->state;
        const auto k = st->detail.find("retries ");
        if (k != std::string::npos)
          m.retries = std::max(m.retries, std::atoi(st->detail.c_str() + k + 8));
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  const ros::WallTime wall0 = ros::WallTime::now();
  while (ros::ok()) {
    {
      std::lock_guard<std::mutex> l(m.mu);
      if (m.have_position) break;
    }
    ASSERT_LT((ros::WallTime::now() - wall0).toSec(), 60.0) << "slave1 never reported a position";
    ros::WallDuration(0.05).sleep();
  }

  // Map frame = master1's start (world (2, 2)); slave1 starts at map (1.5, 0).
  const double ax = 4.0, ay = 1.0;    // A: open floor, reachable
  const double bx = 6.0, by = 5.0;    // B: ringed in the first grid only
  const double cx = 12.0, cy = 12.0;  // C: ringed in every grid
  std::vector<Task> tasks;
  const double places[3][2] = {{ax, ay}, {bx, by}, {cx, cy}};
  for (uint32_t k = 0; k < 3; ++k) {
    Task t;
    t.id = 10 + k;
    t.place.x = places[k][0];
    t.place.y = places[k][1];
    t.group = 0;
    t.detection_time = ros::Time(1.0 + k);
    t.master = "master1";
    tasks.push_back(t);
  }
  const uint32_t A = 10, B = 11, C = 12;
  Position command;
  command.header.frame_id = "map";
  command.tasks = tasks;
  // The rings: attempt k searches k x goal_search (1 m) around the place for a reachable cell;
  // with the slave's inflation (robot_radius 0.65) a ring 1.0-r1 m around the place leaves the
  // first reachable cells at r1 + 0.65 m. B's ring (r1 2.6) holds for two attempts, C's (r1 3.0)
  // for max_task_attempts 3.
  double goal_search = 1.0;
  nh.param("/slave1/slave_agent/goal_search", goal_search, goal_search);
  ASSERT_LT(goal_search * max_attempts, 3.0 + 0.6) << "C's ring is too small for these params";
  const auto open_grid = allocation_test::worldGrid(*world, anchor->x, anchor->y, 0.1);
  auto grid1 = open_grid;
  ring(&grid1, bx, by, 1.0, 2.6);
  ring(&grid1, cx, cy, 1.0, 3.0);
  auto grid2 = open_grid;
  ring(&grid2, cx, cy, 1.0, 3.0);
  ASSERT_TRUE(client.sendPosition("slave1", protocol::PositionId::SLAVE_DESTINATION, command, &err))
      << err;
  ASSERT_TRUE(client.sendFeatureMap("slave1", FeatureMap(), &err)) << err;
  ASSERT_TRUE(client.sendGrid("slave1", grid1, &err)) << err;

  const ros::Time t0 = ros::Time::now();
  ros::Time update_at;
  bool finished = false;
  while (ros::ok() && (ros::Time::now() - t0).toSec() < timeout) {
    bool send_update = false;
    {
      std::lock_guard<std::mutex> l(m.mu);
      // B must not be reported failed or scanned before the map update.
      if (update_at.isZero() && m.scans.count(A) && m.done_at.count(A)) send_update = true;
      if (m.scans.count(B) && m.failed_acks.count(C) && m.state == RobotStatus::STATE_DONE) {
        finished = true;
        break;
      }
    }
    if (send_update) {
      // The map update: the ring around B is gone (the master saw the place is open).
      {
        std::lock_guard<std::mutex> l(m.mu);
        EXPECT_EQ(m.scans.count(B), 0u) << "B was scanned through the ring";
        EXPECT_EQ(m.failed_acks.count(B), 0u) << "B was given up before the map update";
      }
      ASSERT_TRUE(client.sendGrid("slave1", grid2, &err)) << err;
      update_at = ros::Time::now();
      ROS_INFO("test: A done; sent the map update at %.1f s (sim)", (update_at - t0).toSec());
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(1.0).sleep();  // the last statuses
  std::lock_guard<std::mutex> l(m.mu);
  ASSERT_TRUE(finished) << "not finished after " << timeout << " s (sim): scans A " << m.scans[A]
                        << " B " << m.scans[B] << ", C failed acks " << m.failed_acks[C]
                        << ", retries " << m.retries;
  ASSERT_FALSE(update_at.isZero());
  EXPECT_EQ(m.scans[A], 1);
  EXPECT_EQ(m.scans[B], 1) << "B (failed first, open after the map update) scanned once";
  EXPECT_EQ(m.scans.count(C), 0u) << "C is unreachable in every grid";
  EXPECT_TRUE(m.done_at.count(B));
  EXPECT_EQ(m.failed_acks.count(A) + m.failed_acks.count(B), 0u);
  EXPECT_GE(m.failed_acks[C], 1);
  // Retries: B once (after the update), C max_attempts - 1 times.
  EXPECT_GE(m.retries, max_attempts);
  EXPECT_LE(m.retries, max_attempts + 1);
  // C's last attempt waits retry_interval after the one the map update triggered.
  const double c_after = (m.failed_at[C] - update_at).toSec();
  ROS_INFO(
      "test: A done, B done at %.1f s, C failed for good %.1f s after the map update, "
      "%d retries (max_task_attempts %d, retry_interval %.0f s)",
      (m.done_at[B] - t0).toSec(), c_after, m.retries, max_attempts, retry_interval);
  EXPECT_GE(c_after, (max_attempts - 2) * retry_interval - 1.0);
  EXPECT_LE(c_after, (max_attempts - 1) * retry_interval + 120.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "slave_agent_retry_test");
  return RUN_ALL_TESTS();
}
