// rostest (issue 3): two robots see each other in their scans.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>

#include <cmath>
#include <functional>

#include "coop_test/ros_wait.h"

namespace {
using coop_test::waitFor;
}  // namespace

TEST(SimTwoRobots, SeeEachOther) {
  ros::NodeHandle nh;
  sensor_msgs::LaserScan::ConstPtr m, s;
  int nm = 0, ns = 0;
  auto a = nh.subscribe<sensor_msgs::LaserScan>("master1/scan", 5,
                                                [&](const sensor_msgs::LaserScan::ConstPtr& x) {
                                                  m = x;
                                                  ++nm;
                                                });
  auto b = nh.subscribe<sensor_msgs::LaserScan>("slave1/scan", 5,
                                                [&](const sensor_msgs::LaserScan::ConstPtr& x) {
                                                  s = x;
                                                  ++ns;
                                                });
  // The first scans may come before the other robot's pose arrived (at 10x sim time the
  // ground-truth subscriptions connect after many scans): wait until both centre beams
  // return something nearer than any wall, then check the geometry exactly. The nearest
  // wall along a centre beam is slave1's view of the corridor's end at x = 0.2 (4.48 m):
  // a 5 m threshold let the check run before slave1 knew master1 (a CI run read 4.48).
  auto centre_near = [&](const sensor_msgs::LaserScan::ConstPtr& x) {
    return x && !x->ranges.empty() && x->ranges[x->ranges.size() / 2] < 2.0f;
  };
  ASSERT_TRUE(waitFor([&] { return nm >= 5 && ns >= 5; }, 60.0));
  EXPECT_TRUE(waitFor([&] { return centre_near(m) && centre_near(s); }, 30.0))
      << "the robots never saw each other within 30 s";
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

// The robot-robot collision of odete_sim: both robots drive into each other, stop with a
// collision report, and can then back apart. Each driver checks its next pose against the
// other's last reported pose, so two robots moving in the same step can end up overlapping;
// with only "moves away from walls" accepted out of a collision they stayed locked for good
// (a lab scenario run: master2 and slave2 from 13.5 s sim to the timeout). A move that
// shrinks the overlap is accepted now.
TEST(SimTwoRobots, CollideAndBackApart) {
  ros::NodeHandle nh;
  geometry_msgs::PoseStamped::ConstPtr pm, ps;
  std::string cm, cs;
  auto a = nh.subscribe<geometry_msgs::PoseStamped>(
      "master1/ground_truth/pose", 5,
      [&](const geometry_msgs::PoseStamped::ConstPtr& x) { pm = x; });
  auto b = nh.subscribe<geometry_msgs::PoseStamped>(
      "slave1/ground_truth/pose", 5,
      [&](const geometry_msgs::PoseStamped::ConstPtr& x) { ps = x; });
  auto ca = nh.subscribe<std_msgs::String>(
      "master1/collision", 5, [&](const std_msgs::String::ConstPtr& x) { cm = x->data; });
  auto cb = nh.subscribe<std_msgs::String>(
      "slave1/collision", 5, [&](const std_msgs::String::ConstPtr& x) { cs = x->data; });
  ros::Publisher vm = nh.advertise<geometry_msgs::Twist>("master1/cmd_vel", 5);
  ros::Publisher vs = nh.advertise<geometry_msgs::Twist>("slave1/cmd_vel", 5);
  ASSERT_TRUE(waitFor(
      [&] { return pm && ps && vm.getNumSubscribers() > 0 && vs.getNumSubscribers() > 0; }, 60.0));
  const auto distance = [&] {
    return std::hypot(pm->pose.position.x - ps->pose.position.x,
                      pm->pose.position.y - ps->pose.position.y);
  };
  // Commands every 10 wall ms (the drivers stop on a command older than 0.5 sim s = 50 wall ms
  // at 10x) until the condition holds or the wall timeout passes.
  const auto drive = [&](double v, const std::function<bool()>& until, double timeout) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end) {
      vm.publish(t);
      vs.publish(t);
      ros::spinOnce();
      if (until()) return true;
      ros::WallDuration(0.01).sleep();
    }
    return false;
  };
  const double d_start = distance();
  // Facing each other 2 m apart (centres): forward until both report the collision.
  ASSERT_TRUE(drive(
      0.3, [&] { return !cm.empty() && !cs.empty(); }, 30.0))
      << "collisions: master1 '" << cm << "', slave1 '" << cs << "', distance " << distance();
  drive(
      0.0, [] { return false; }, 0.3);
  const double d_hit = distance();
  EXPECT_LT(d_hit, d_start - 0.5);
  EXPECT_NE(cm.find("another robot"), std::string::npos) << cm;
  EXPECT_NE(cs.find("another robot"), std::string::npos) << cs;
  // Backwards: each robot must get out of the collision (master1 backs towards the west end
  // wall, so a rule that wants more wall clearance refuses it while the bodies overlap).
  const geometry_msgs::Point hm = pm->pose.position, hs = ps->pose.position;
  const auto moved = [](const geometry_msgs::PoseStamped::ConstPtr& p,
                        const geometry_msgs::Point& q) {
    return std::hypot(p->pose.position.x - q.x, p->pose.position.y - q.y);
  };
  EXPECT_TRUE(drive(
      -0.3, [&] { return moved(pm, hm) > 0.25 && moved(ps, hs) > 0.25; }, 20.0))
      << "stuck in the collision: master1 moved " << moved(pm, hm) << " m, slave1 " << moved(ps, hs)
      << " m back";
  EXPECT_GT(distance(), d_hit + 0.4);
}

// sim_collision.test: slave1 starts with its body overlapping master1's (centres 0.55 m apart,
// radii 0.40); slave1 stands still and master1 backs away, towards the west end wall. The old
// rule (a move out of a collision only when the wall clearance grows) refused every such move
// and the robots stayed locked; a move that shrinks the overlap is accepted.
TEST(SimTwoRobots, BackOutOfOverlap) {
  ros::NodeHandle nh;
  geometry_msgs::PoseStamped::ConstPtr pm, ps;
  auto a = nh.subscribe<geometry_msgs::PoseStamped>(
      "master1/ground_truth/pose", 5,
      [&](const geometry_msgs::PoseStamped::ConstPtr& x) { pm = x; });
  auto b = nh.subscribe<geometry_msgs::PoseStamped>(
      "slave1/ground_truth/pose", 5,
      [&](const geometry_msgs::PoseStamped::ConstPtr& x) { ps = x; });
  ros::Publisher vm = nh.advertise<geometry_msgs::Twist>("master1/cmd_vel", 5);
  ASSERT_TRUE(waitFor([&] { return pm && ps && vm.getNumSubscribers() > 0; }, 60.0));
  // master1's driver must know slave1's pose before the first command (else it is not a collision).
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();
  const geometry_msgs::Point start = pm->pose.position;
  ASSERT_LT(std::hypot(start.x - ps->pose.position.x, start.y - ps->pose.position.y), 0.75);
  geometry_msgs::Twist back;
  back.linear.x = -0.3;
  const auto moved = [&] {
    return std::hypot(pm->pose.position.x - start.x, pm->pose.position.y - start.y);
  };
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < end && moved() < 0.3) {
    vm.publish(back);
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  EXPECT_GT(moved(), 0.3) << "master1 locked in the overlap: moved " << moved() << " m";
  EXPECT_LT(pm->pose.position.x, start.x - 0.25);  // backwards, i.e. out of the overlap
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_two_robots");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
