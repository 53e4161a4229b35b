// rostest (issue 3): two robots see each other in their scans.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <cmath>

#include "coop_test/ros_wait.h"

namespace {
using coop_test::waitFor;
}  // namespace

TEST(SimTwoRobots, SeeEachOther) {
  ros::NodeHandle nh;
  sensor_msgs::LaserScan::ConstPtr m, s;
  int nm = 0, ns = 0;
  auto a = nh.subscribe<sensor_msgs::LaserScan>("master1/scan", 5, [&](const sensor_msgs::LaserScan::ConstPtr& x) {
    m = x;
    ++nm;
  });
  auto b = nh.subscribe<sensor_msgs::LaserScan>("slave1/scan", 5, [&](const sensor_msgs::LaserScan::ConstPtr& x) {
    s = x;
    ++ns;
  });
  // The first scans may come before the other robot's pose arrived (at 10x sim time the
  // ground-truth subscriptions connect after many scans): wait until both centre beams
  // return something nearer than the corridor, then check the geometry exactly.
  auto centre_near = [&](const sensor_msgs::LaserScan::ConstPtr& x) {
    return x && !x->ranges.empty() && x->ranges[x->ranges.size() / 2] < 5.0f;
  };
  ASSERT_TRUE(waitFor([&] { return nm >= 5 && ns >= 5; }, 60.0));
  waitFor([&] { return centre_near(m) && centre_near(s); }, 30.0);
  // master1: laser at x = 3.30 facing +x; slave1's body (URDF box, base x -0.30..0.40)
  // turned to face -x spans x 4.60..5.30: the centre beam returns 1.30 m. Same for slave1
  // looking at master1 (laser at 4.70, master1's front at 3.40). Without the other robot
  // the centre beam would run down the corridor (> 20 m).
  const size_t c = m->ranges.size() / 2;
  EXPECT_NEAR(m->ranges[c], 1.30, 0.05);
  EXPECT_NEAR(s->ranges[c], 1.30, 0.05);
  // The robot is 0.55 m wide: at 1.3 m it covers about 2 atan(0.275 / 1.3) = 24 deg = 48 beams.
  int hits = 0;
  for (float r : m->ranges) hits += std::abs(r - 1.30) < 0.1 || (r > 1.2 && r < 1.45);
  EXPECT_GT(hits, 30);
  EXPECT_LT(hits, 70);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_two_robots");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
