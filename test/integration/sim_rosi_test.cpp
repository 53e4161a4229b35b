// rostest for rosi_sim (issue 3).
#include <coop_mapping/RosiLine.h>
#include <coop_mapping/StartScan.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/UInt32.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>

#include "coop_test/ros_wait.h"

namespace {
using coop_test::waitFor;
}  // namespace

TEST(SimRosi, ScanOnRequestBusyAndLines) {
  ros::NodeHandle nh;
  std::vector<coop_mapping::RosiLine::ConstPtr> lines;
  int finished = 0, images = 0;
  auto sub = nh.subscribe<coop_mapping::RosiLine>(
      "rosi/lines", 500, [&](const coop_mapping::RosiLine::ConstPtr& m) { lines.push_back(m); });
  auto done = nh.subscribe<std_msgs::UInt32>(
      "rosi/scan_finished", 5, [&](const std_msgs::UInt32::ConstPtr&) { ++finished; });
  auto img = nh.subscribe<sensor_msgs::Image>(
      "rosi/camera/image_raw", 2, [&](const sensor_msgs::Image::ConstPtr& m) {
        if (m->width == 1280 && m->height == 960 && m->encoding == "bgr8") ++images;
      });
  ASSERT_TRUE(ros::service::waitForService("rosi/start", 30000));
  // Connected to the publishers before the scan starts (no line may be lost).
  ASSERT_TRUE(
      waitFor([&] { return sub.getNumPublishers() > 0 && done.getNumPublishers() > 0; }, 30.0));
  coop_mapping::StartScan srv;
  // The pose of the slave must have arrived; retry while rosi_sim says so.
  ASSERT_TRUE(waitFor(
      [&] {
        srv.request.task_id = 7;
        srv.request.duration = 0.0;
        return ros::service::call("rosi/start", srv) && srv.response.accepted;
      },
      30.0))
      << srv.response.message;
  const uint32_t id = srv.response.scan_id;
  coop_mapping::StartScan again;
  ASSERT_TRUE(ros::service::call("rosi/start", again));
  EXPECT_FALSE(again.response.accepted);
  EXPECT_NE(again.response.message.find("busy"), std::string::npos) << again.response.message;
  ASSERT_TRUE(waitFor([&] { return finished > 0; }, 90.0));
  waitFor([&] { return lines.size() >= 120u; }, 5.0);  // scan_finished may overtake lines
  ASSERT_EQ(lines.size(), 120u);                       // half a turn in 6 s at 20 Hz
  size_t points = 0;
  for (size_t k = 0; k < lines.size(); ++k) {
    const auto& l = *lines[k];
    EXPECT_EQ(l.scan_id, id);
    EXPECT_EQ(l.line_index, k);
    EXPECT_EQ(l.header.frame_id, "slave1/rosi");
    EXPECT_NEAR(l.rotation_angle, k * (M_PI / 6) / 20, 1e-9);
    EXPECT_NEAR(l.rotation_speed, M_PI / 6, 1e-9);
    EXPECT_NEAR(l.line_duration, 0.02, 1e-12);
    EXPECT_NEAR((l.header.stamp - lines[0]->header.stamp).toSec(), k * 0.05, 1e-6);
    points += l.ranges.size();
    ASSERT_EQ(l.intensities.size(), l.ranges.size());
  }
  EXPECT_EQ(points, 48120u);
  EXPECT_NEAR(lines[0]->angle_min, -50 * M_PI / 180, 1e-6);
  // Centre beam (alpha = 0, along the rotation axis) from the RoSi at (1.70, 5, 0.80): the
  // head beacon of master1 (r = 3 cm at x = 3.32, z 0.65..0.85) at 3.29 - 1.70 = 1.59 m,
  // with very high remission (5.3.2).
  EXPECT_NEAR(lines[0]->ranges[200], 1.59, 0.06);
  EXPECT_GT(lines[0]->intensities[200], 0.9f);
  EXPECT_GE(images, 1);
  // After the scan a new request is accepted again.
  coop_mapping::StartScan third;
  ASSERT_TRUE(ros::service::call("rosi/start", third));
  EXPECT_TRUE(third.response.accepted) << third.response.message;
  EXPECT_EQ(third.response.scan_id, id + 1);
  // The rotation tf rosi -> rosi_scanner exists.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  EXPECT_TRUE(waitFor(
      [&] { return buffer.canTransform("slave1/rosi", "slave1/rosi_scanner", ros::Time(0)); },
      20.0));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_rosi_node");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
