// Conversions of the stereo_features node (no ROS master needed).
#include <gtest/gtest.h>

#include "coop_mapping/ros/features_conversions.h"

using namespace coop_mapping;

namespace {
Eigen::Isometry3d mount() {
  // odete2_master.urdf: stereo_left_optical at (0.2, 0.06, 1.1), z forward, x right, y down.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0.2, 0.06, 1.1);
  return T;
}
}  // namespace

TEST(FeaturesConversions, ObservationInCameraAndBaseFrames) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  C(0, 0) = 1e-4;  // optical x = -base y
  C(2, 2) = 4e-2;  // optical z = base x
  const LandmarkObservation o = features_ros::makeObservation(
      LandmarkObservation::CLASS_DOOR, Eigen::Vector3d(0.5, -0.1, 5.0), C, mount());
  EXPECT_DOUBLE_EQ(o.point.z, 5.0);
  EXPECT_NEAR(o.point_base.x, 5.2, 1e-12);
  EXPECT_NEAR(o.point_base.y, -0.44, 1e-12);
  EXPECT_NEAR(o.point_base.z, 1.2, 1e-12);
  EXPECT_NEAR(o.covariance[0], 4e-2, 1e-15);  // base xx
  EXPECT_NEAR(o.covariance[4], 1e-4, 1e-15);  // base yy
  EXPECT_NEAR(o.covariance[8], 0.0, 1e-15);
  // Range/bearing/elevation from the camera origin (sensor offset) in base axes.
  EXPECT_NEAR(o.range, std::sqrt(25.0 + 0.25 + 0.01), 1e-12);
  EXPECT_NEAR(o.bearing, std::atan2(-0.5, 5.0), 1e-12);
  EXPECT_NEAR(o.elevation, std::atan2(0.1, std::hypot(5.0, 0.5)), 1e-12);
}

TEST(FeaturesConversions, DoorCornersBecomePointFeatures) {
  features::ExtractionResult r;
  features::StereoFeature f;
  f.cls = features::FeatureClass::DOOR;
  f.point = Eigen::Vector3d(0, 0, 5);
  f.covariance = Eigen::Matrix3d::Identity() * 1e-3;
  f.visibility = 0.4;
  f.left.region.bbox = cv::Rect(10, 20, 30, 40);
  features::Corner c;
  c.left = cv::Point2d(100.25, 50.5);
  c.disparity = 12;
  c.point = Eigen::Vector3d(-0.5, -0.9, 5);
  c.covariance = Eigen::Matrix3d::Identity() * 1e-3;
  f.corners = {c, c};
  r.features.push_back(f);
  std_msgs::Header h;
  h.frame_id = "master1/stereo_left_optical";
  const LandmarkObservationArray m = features_ros::toMessage(r, mount(), h);
  ASSERT_EQ(m.observations.size(), 3u);
  EXPECT_EQ(m.header.frame_id, h.frame_id);
  EXPECT_EQ(m.observations[0].landmark_class, LandmarkObservation::CLASS_DOOR);
  EXPECT_EQ(m.observations[0].bbox_width, 30);
  ASSERT_EQ(m.observations[0].corners.size(), 2u);
  EXPECT_DOUBLE_EQ(m.observations[0].corners[0].z, 12);
  EXPECT_EQ(m.observations[1].landmark_class, LandmarkObservation::CLASS_DOOR_CORNER);
  EXPECT_NEAR(m.observations[1].point_base.z, 2.0, 1e-12);
}

TEST(FeaturesConversions, CameraInfoOfARectifiedPair) {
  sensor_msgs::CameraInfo l, r;
  l.width = r.width = 640;
  l.height = r.height = 480;
  l.P = {500, 0, 319.5, 0, 0, 500, 239.5, 0, 0, 0, 1, 0};
  r.P = l.P;
  r.P[3] = -60;
  features::StereoCamera cam;
  std::string err;
  ASSERT_TRUE(features_ros::cameraFromInfo(l, r, &cam, &err)) << err;
  EXPECT_NEAR(cam.baseline, 0.12, 1e-12);
  r.width = 320;
  EXPECT_FALSE(features_ros::cameraFromInfo(l, r, &cam, &err));
  r.width = 640;
  r.P[3] = 0;  // unrectified / missing Tx
  EXPECT_FALSE(features_ros::cameraFromInfo(l, r, &cam, &err));
  EXPECT_FALSE(err.empty());
}
