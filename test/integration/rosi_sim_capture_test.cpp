// rostest: a simulated slave scan (rosi_sim in lab_20x20) is assembled by rosi_capture, its
// door found at the world's door position, and master1 located by its beacons.
#include <coop_mapping/LandmarkObservationArray.h>
#include <coop_mapping/RobotPoseDetection.h>
#include <coop_mapping/RosiScanStatus.h>
#include <coop_mapping/ScanResult.h>
#include <coop_mapping/StartScan.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <vector>

namespace {
// World (lab_20x20.world.yaml): door at (3.0, 0.2), yaw pi/2, 1 x 2 m, leaf recessed 4 cm
// (leaf face at y = 0.16), centre height 1.0 m. slave1 at (3, 4) facing -y; rosi 0.2 m ahead
// and 0.8 m up, so the leaf centre is at x = 3.8 - 0.16, y = 0, z = 0.2 in slave1/rosi.
constexpr double kDoorX = 3.64, kDoorY = 0.0, kDoorZ = 0.2;
// master1 at its start (2, 2, 0) in the world = map origin; slave1 base in map: (1, 2, -pi/2).
// master1 in slave1/base_link: R(pi/2) * (-1, -2) = (2, -1), theta = pi/2.
constexpr double kMasterX = 2.0, kMasterY = -1.0, kMasterTheta = M_PI / 2.0;
}  // namespace

TEST(RosiSimCapture, SimulatedScanIsAssembledAndTheDoorFound) {
  ros::NodeHandle nh;
  std::vector<coop_mapping::ScanResult> done;
  std::vector<coop_mapping::RosiScanStatus> status;
  std::vector<coop_mapping::LandmarkObservationArray> features;
  std::vector<coop_mapping::RobotPoseDetection> master;
  auto s1 = nh.subscribe<coop_mapping::ScanResult>("slave1/rosi/scan_done", 2,
                                                   [&](const auto& m) { done.push_back(*m); });
  auto s2 = nh.subscribe<coop_mapping::RosiScanStatus>(
      "slave1/rosi/scan_status", 2, [&](const auto& m) { status.push_back(*m); });
  auto s3 = nh.subscribe<coop_mapping::LandmarkObservationArray>(
      "slave1/rosi/features", 2, [&](const auto& m) { features.push_back(*m); });
  auto s4 = nh.subscribe<coop_mapping::RobotPoseDetection>(
      "slave1/rosi/master_pose", 2, [&](const auto& m) { master.push_back(*m); });

  // The simulation is up when tf reaches the RoSi from the map frame.
  tf2_ros::Buffer tf;
  tf2_ros::TransformListener listener(tf);
  std::string tf_err;
  const ros::WallTime tf_end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && !tf.canTransform("map", "slave1/rosi", ros::Time(0)) &&
         ros::WallTime::now() < tf_end) {
    ros::WallDuration(0.1).sleep();
  }
  tf.canTransform("map", "slave1/rosi", ros::Time(0), &tf_err);
  ASSERT_TRUE(tf.canTransform("map", "slave1/rosi", ros::Time(0))) << tf_err;
  auto client = nh.serviceClient<coop_mapping::StartScan>("slave1/rosi/scan");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(30.0)));
  // rosi_sim needs the ground-truth pose and rosi_capture the line connection: retry.
  coop_mapping::StartScan srv;
  srv.request.task_id = 3;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && ros::WallTime::now() < give_up) {
    ASSERT_TRUE(client.call(srv));
    if (srv.response.accepted) break;
    ros::WallDuration(0.5).sleep();
  }
  ASSERT_TRUE(srv.response.accepted) << srv.response.message;

  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::ok() && status.empty() && ros::WallTime::now() < end) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
  }
  ros::WallTime settle = ros::WallTime::now() + ros::WallDuration(0.5);
  while (ros::WallTime::now() < settle) ros::spinOnce(), ros::WallDuration(0.02).sleep();
  ASSERT_FALSE(status.empty()) << "no scan status";
  EXPECT_TRUE(status[0].complete) << status[0].message;
  EXPECT_EQ(status[0].lines_received, 120u);
  EXPECT_EQ(status[0].lines_rejected, 0u);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].task_id, 3u);
  EXPECT_GT(done[0].cloud.width * done[0].cloud.height, 45000u);  // a closed room: ~48,120
  // Scanning pose: slave1/rosi in map = (1, 1.8, 0.8), heading -pi/2.
  EXPECT_NEAR(done[0].scan_pose.position.x, 1.0, 0.01);
  EXPECT_NEAR(done[0].scan_pose.position.y, 1.8, 0.01);
  EXPECT_NEAR(done[0].scan_pose.position.z, 0.8, 0.01);

  ASSERT_EQ(features.size(), 1u);
  int doors = 0;
  for (const auto& o : features[0].observations) {
    if (o.landmark_class != coop_mapping::LandmarkObservation::CLASS_DOOR) continue;
    ++doors;
    EXPECT_NEAR(o.point.x, kDoorX, 0.05);
    EXPECT_NEAR(o.point.y, kDoorY, 0.05);
    EXPECT_NEAR(o.point.z, kDoorZ, 0.05);
  }
  EXPECT_EQ(doors, 1);

  ASSERT_EQ(master.size(), 1u);
  EXPECT_NEAR(master[0].pose.x, kMasterX, 0.04);
  EXPECT_NEAR(master[0].pose.y, kMasterY, 0.04);
  EXPECT_NEAR(std::remainder(master[0].pose.theta - kMasterTheta, 2 * M_PI), 0.0,
              3.0 * M_PI / 180.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rosi_sim_capture_test");
  return RUN_ALL_TESTS();
}
