// PoseWithCovariance <-> planar pose + 3x3 covariance (ekf_slam's slam/pose, slam/frame_pose
// and its ~initial_pose_topic), including the bad initial poses the node must refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop_mapping/ros/slam_conversions.h"

using namespace coop_mapping;

TEST(SlamConversions, PoseWithCovarianceRoundTrip) {
  const Eigen::Vector3d pose(1.5, -2.25, 2.9);
  Eigen::Matrix3d cov;
  cov << 0.04, 0.01, 0.002, 0.01, 0.09, -0.003, 0.002, -0.003, 0.01;
  const auto msg = slam_ros::toPoseWithCovariance(pose, cov);
  // x, y, yaw at rows/columns 0, 1, 5 of the 6x6.
  EXPECT_DOUBLE_EQ(msg.covariance[0], 0.04);
  EXPECT_DOUBLE_EQ(msg.covariance[1 * 6 + 5], -0.003);
  EXPECT_DOUBLE_EQ(msg.covariance[5 * 6 + 5], 0.01);
  EXPECT_DOUBLE_EQ(msg.covariance[2 * 6 + 2], 0.0);
  Eigen::Vector3d p;
  Eigen::Matrix3d c;
  std::string why;
  ASSERT_TRUE(slam_ros::fromPoseWithCovariance(msg, &p, &c, &why)) << why;
  EXPECT_NEAR((p - pose).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c - cov).norm(), 0.0, 1e-15);
}

TEST(SlamConversions, BadInitialPosesAreRefused) {
  const auto good = slam_ros::toPoseWithCovariance(Eigen::Vector3d(1, 2, 0.5),
                                                   Eigen::Matrix3d::Identity() * 0.01);
  Eigen::Vector3d p(7, 7, 7);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  std::string why;

  auto m = good;
  m.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(slam_ros::fromPoseWithCovariance(m, &p, &c, &why));
  EXPECT_NE(why.find("non-finite pose"), std::string::npos) << why;
  EXPECT_EQ(p, Eigen::Vector3d(7, 7, 7));  // untouched

  m = good;
  m.pose.orientation.w = 0.0;
  m.pose.orientation.z = 0.0;  // zero quaternion
  EXPECT_FALSE(slam_ros::fromPoseWithCovariance(m, &p, &c, &why));
  EXPECT_NE(why.find("quaternion"), std::string::npos) << why;

  m = good;
  m.covariance[7] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(slam_ros::fromPoseWithCovariance(m, &p, &c, &why));
  EXPECT_NE(why.find("covariance"), std::string::npos) << why;

  m = good;
  m.covariance[35] = -0.1;
  EXPECT_FALSE(slam_ros::fromPoseWithCovariance(m, &p, &c, &why));
  EXPECT_NE(why.find("negative variance"), std::string::npos) << why;

  // An all-zero covariance (a known start, A.12) is fine.
  m = good;
  for (double& v : m.covariance) v = 0.0;
  ASSERT_TRUE(slam_ros::fromPoseWithCovariance(m, &p, &c, &why)) << why;
  EXPECT_NEAR(p(2), 0.5, 1e-12);
  EXPECT_EQ(c, Eigen::Matrix3d::Zero());
}
