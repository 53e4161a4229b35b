// rostest for odete_sim (issue 3): topics, frames, tf, motion, bad input.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <map>

#include "coop_mapping/sim/world.h"
#include "coop_test/ros_wait.h"

namespace {

template <class M>
struct Latest {
  typename M::ConstPtr msg;
  int count = 0;
  ros::Subscriber sub;
  void start(ros::NodeHandle& nh, const std::string& topic) {
    sub = nh.subscribe<M>(topic, 5, [this](const typename M::ConstPtr& m) {
      msg = m;
      ++count;
    });
  }
};

using coop_test::waitFor;

void spinSim(double sim_seconds) {
  const ros::Time end = ros::Time::now() + ros::Duration(sim_seconds);
  waitFor([&] { return ros::Time::now() >= end; }, 60.0);
}

}  // namespace

TEST(SimDriver, PublishesSensorsWithConsistentFrames) {
  ros::NodeHandle nh;
  Latest<sensor_msgs::LaserScan> scan;
  Latest<nav_msgs::Odometry> odom;
  Latest<sensor_msgs::Image> left, right;
  Latest<sensor_msgs::CameraInfo> linfo, rinfo;
  Latest<geometry_msgs::PoseStamped> gt;
  scan.start(nh, "scan");
  odom.start(nh, "odom");
  left.start(nh, "stereo/left/image_raw");
  right.start(nh, "stereo/right/image_raw");
  linfo.start(nh, "stereo/left/camera_info");
  rinfo.start(nh, "stereo/right/camera_info");
  gt.start(nh, "ground_truth/pose");
  ASSERT_TRUE(waitFor(
      [&] {
        return scan.count > 0 && odom.count > 0 && left.count > 0 && right.count > 0 &&
               linfo.count > 0 && rinfo.count > 0 && gt.count > 0;
      },
      60.0));
  // Scan: LMS200, 180 deg at 0.5 deg, frame master1/laser; a closed building: all returns.
  EXPECT_EQ(scan.msg->header.frame_id, "master1/laser");
  ASSERT_EQ(scan.msg->ranges.size(), 361u);
  EXPECT_NEAR(scan.msg->angle_min, -M_PI / 2, 1e-6);
  EXPECT_NEAR(scan.msg->angle_max, M_PI / 2, 1e-6);
  // Ranges agree with the world's ideal ranges (noise: 5 mm sigma, +-15 mm systematic,
  // 10 mm rounding; the door recesses are included in both).
  std::string err;
  const auto world = coop_mapping::sim::World::load("corridor_30x10", &err);
  ASSERT_TRUE(world) << err;
  const auto start = world->startPose("master1");
  ASSERT_TRUE(start);
  std::vector<float> ideal(361);
  world->planarScan(start->x + 0.30 * std::cos(start->theta),
                    start->y + 0.30 * std::sin(start->theta), 0.30, start->theta - M_PI / 2,
                    M_PI / 360, 361, 80.0, nullptr, ideal.data());
  for (size_t i = 0; i < 361; ++i) {
    ASSERT_TRUE(std::isfinite(scan.msg->ranges[i])) << i;
    EXPECT_NEAR(scan.msg->ranges[i], ideal[i], 0.015 + 5 * 0.005 + 0.005) << i;
  }
  // Odometry and ground truth frames; master1 starts at the map origin.
  EXPECT_EQ(odom.msg->header.frame_id, "master1/odom");
  EXPECT_EQ(odom.msg->child_frame_id, "master1/base_link");
  EXPECT_EQ(gt.msg->header.frame_id, "map");
  EXPECT_NEAR(gt.msg->pose.position.x, 0.0, 1e-9);
  EXPECT_NEAR(gt.msg->pose.position.y, 0.0, 1e-9);
  // Images and camera_info.
  EXPECT_EQ(left.msg->encoding, "bgr8");
  EXPECT_EQ(left.msg->width, 640u);
  EXPECT_EQ(left.msg->height, 480u);
  EXPECT_EQ(left.msg->data.size(), 640u * 480u * 3u);
  EXPECT_EQ(left.msg->header.frame_id, "master1/stereo_left_optical");
  EXPECT_EQ(right.msg->header.frame_id, "master1/stereo_right_optical");
  EXPECT_EQ(linfo.msg->header.frame_id, "master1/stereo_left_optical");
  EXPECT_DOUBLE_EQ(linfo.msg->P[3], 0.0);
  EXPECT_NEAR(rinfo.msg->P[3], -rinfo.msg->P[0] * 0.12, 1e-9);  // Tx = -f B, B from the URDF
  EXPECT_EQ(linfo.msg->width, 640u);
  // tf: odom -> base_link from the driver, the mounts from robot_description.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  geometry_msgs::TransformStamped t;
  ASSERT_TRUE(waitFor(
      [&] {
        return buffer.canTransform("master1/odom", "master1/stereo_left_optical", ros::Time(0));
      },
      30.0));
  t = buffer.lookupTransform("master1/base_link", "master1/laser", ros::Time(0));
  EXPECT_NEAR(t.transform.translation.x, 0.30, 1e-9);
  EXPECT_NEAR(t.transform.translation.z, 0.30, 1e-9);
  t = buffer.lookupTransform("master1/stereo_left_optical", "master1/stereo_right_optical",
                             ros::Time(0));
  EXPECT_NEAR(t.transform.translation.x, 0.12, 1e-9);  // the right camera is +B along x
  // On-request capture.
  const int before = left.count;
  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::waitForService("stereo/capture", 10000));
  ASSERT_TRUE(ros::service::call("stereo/capture", srv));
  EXPECT_TRUE(srv.response.success);
  EXPECT_TRUE(waitFor([&] { return left.count > before; }, 10.0));
}

TEST(SimDriver, CmdVelMovesTheRobotAndNaNIsIgnored) {
  ros::NodeHandle nh;
  Latest<geometry_msgs::PoseStamped> gt;
  Latest<nav_msgs::Odometry> odom;
  gt.start(nh, "ground_truth/pose");
  odom.start(nh, "odom");
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  ASSERT_TRUE(waitFor([&] { return gt.count > 0 && cmd.getNumSubscribers() > 0; }, 30.0));
  const double x0 = gt.msg->pose.position.x;
  // NaN commands: ignored (the robot stays).
  geometry_msgs::Twist bad;
  bad.linear.x = std::nan("");
  for (int i = 0; i < 10; ++i) {
    cmd.publish(bad);
    spinSim(0.1);
  }
  EXPECT_NEAR(gt.msg->pose.position.x, x0, 1e-9);
  // 0.4 m/s straight for 2.0 s of simulated time (commands every 0.1 s < cmd_timeout).
  geometry_msgs::Twist go;
  go.linear.x = 0.4;
  const ros::Time t0 = ros::Time::now();
  while (ros::ok() && (ros::Time::now() - t0).toSec() < 2.0) {
    cmd.publish(go);
    spinSim(0.1);
  }
  geometry_msgs::Twist stop;
  cmd.publish(stop);
  spinSim(1.0);  // cmd_timeout 0.5 s: stopped for sure
  const double moved = gt.msg->pose.position.x - x0;
  EXPECT_NEAR(moved, 0.8, 0.1);
  EXPECT_NEAR(gt.msg->pose.position.y, 0.0, 1e-6);
  // Odometry follows with wheel noise (eq. A.8): a few cm after 0.8 m.
  EXPECT_NEAR(odom.msg->pose.pose.position.x, gt.msg->pose.position.x, 0.05);
  EXPECT_GT(odom.msg->pose.covariance[0], 0.0);
  // A speed above 1.2 m/s is limited: 3 m/s for 1 s moves at most 1.2 m.
  const double x1 = gt.msg->pose.position.x;
  go.linear.x = 3.0;
  const ros::Time t1 = ros::Time::now();
  while (ros::ok() && (ros::Time::now() - t1).toSec() < 1.0) {
    cmd.publish(go);
    spinSim(0.1);
  }
  cmd.publish(stop);
  spinSim(1.0);
  EXPECT_LE(gt.msg->pose.position.x - x1, 1.2 * 1.0 + 0.6 * 1.2 + 0.05);  // + up to cmd_timeout
  EXPECT_GT(gt.msg->pose.position.x - x1, 1.0);
}

// Driving backwards into the hall's west wall (x = 0.2 in the world, 2.8 m behind the start
// in the map frame): the robot stops with its collision disc (r = 0.40 at +0.05 m) clear of
// the wall and reports the collision.
TEST(SimDriver, CollisionStopsAndIsReported) {
  ros::NodeHandle nh;
  Latest<geometry_msgs::PoseStamped> gt;
  gt.start(nh, "ground_truth/pose");
  std::string report;
  auto col = nh.subscribe<std_msgs::String>(
      "collision", 5, [&](const std_msgs::String::ConstPtr& m) { report = m->data; });
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  ASSERT_TRUE(waitFor([&] { return gt.count > 0 && cmd.getNumSubscribers() > 0; }, 30.0));
  geometry_msgs::Twist back;
  back.linear.x = -1.0;
  const ros::Time t0 = ros::Time::now();
  while (ros::ok() && (ros::Time::now() - t0).toSec() < 8.0 && report.empty()) {
    cmd.publish(back);
    spinSim(0.1);
  }
  cmd.publish(geometry_msgs::Twist());
  spinSim(0.5);
  EXPECT_NE(report.find("wall"), std::string::npos) << report;
  // World x of the disc centre = 3.0 + map x + 0.05 must keep 0.40 from the wall at 0.2.
  const double disc_x = 3.0 + gt.msg->pose.position.x + 0.05;
  EXPECT_GE(disc_x - 0.40, 0.2 - 1e-6);
  EXPECT_LT(disc_x - 0.40, 0.2 + 0.1);  // and it did drive up to the wall
}

// /diagnostics: the driver's odom and scan rates (configured 50 / 10 Hz, sim time) are OK and
// named after the node; the body's collision state is reported.
TEST(SimDriver, DiagnosticsReportTopicRates) {
  ros::NodeHandle nh;
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> seen;
  auto sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20, [&seen](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status) seen[st.name] = st;
      });
  const auto find = [&seen](const std::string& suffix) -> const diagnostic_msgs::DiagnosticStatus* {
    for (const auto& kv : seen)
      if (kv.first.size() >= suffix.size() &&
          kv.first.compare(kv.first.size() - suffix.size(), suffix.size(), suffix) == 0)
        return &kv.second;
    return nullptr;
  };
  // The rate window fills within a few seconds of sim time; the first reports may still warn.
  ASSERT_TRUE(waitFor(
      [&] {
        const auto* o = find(": odom topic status");
        const auto* sc = find(": scan topic status");
        return o && sc && o->level == diagnostic_msgs::DiagnosticStatus::OK &&
               sc->level == diagnostic_msgs::DiagnosticStatus::OK;
      },
      60.0));
  const auto* o = find(": odom topic status");
  ASSERT_NE(o, nullptr);
  EXPECT_NE(o->name.find("odete_sim"), std::string::npos) << o->name;
  EXPECT_NE(o->hardware_id.find("master1"), std::string::npos) << o->hardware_id;
  const auto* body = find(": body");
  ASSERT_NE(body, nullptr);
  // The previous test drove the robot into a wall: WARN "in collision" (OK "free" otherwise).
  if (body->message == "in collision")
    EXPECT_EQ(body->level, diagnostic_msgs::DiagnosticStatus::WARN);
  else
    EXPECT_EQ(body->message, "free");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_driver");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
