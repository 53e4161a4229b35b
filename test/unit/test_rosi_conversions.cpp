// rosi message conversions: PointCloud2 layout and packing, camera_info -> camera model,
// landmark observations in the rosi and base frames, the mesh marker.
#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>

#include "coop_mapping/ros/rosi_conversions.h"

using namespace coop_mapping;

namespace {
rosi::RangeImage smallImage() {
  rosi::LineData l;
  l.scan_id = 1;
  l.rotation_speed = M_PI / 6.0;
  l.line_duration = 0.02;
  l.angle_min = -0.1f;
  l.angle_increment = 0.1f;
  l.range_max = 80.0f;
  l.ranges = {2.0f, std::numeric_limits<float>::infinity(), 3.0f};
  l.intensities = {0.5f, 0.0f, 0.98f};
  rosi::GeometryConfig cfg;
  cfg.points_per_line = 3;
  rosi::RangeImage img;
  std::string err;
  EXPECT_TRUE(rosi::assembleRangeImage({l}, cfg, &img, nullptr, &err)) << err;
  img.rgb[2] = {255, 10, 1};
  return img;
}
}  // namespace

TEST(RosiConversions, PointCloudHasTheFieldsAndOnlyValidPoints) {
  const rosi::RangeImage img = smallImage();
  const auto cloud = toPointCloud2(img, "slave1/rosi", ros::Time(5.0));
  EXPECT_EQ(cloud.header.frame_id, "slave1/rosi");
  EXPECT_EQ(cloud.width * cloud.height, 2u);  // the no-return point is dropped
  EXPECT_TRUE(cloud.is_dense);
  ASSERT_EQ(cloud.fields.size(), 5u);
  EXPECT_EQ(cloud.fields[3].name, "intensity");
  EXPECT_EQ(cloud.fields[4].name, "rgb");
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), in(cloud, "intensity"),
      rgb(cloud, "rgb");
  EXPECT_NEAR(*x, 2.0 * std::cos(-0.1), 1e-6);
  ++x, ++in, ++rgb;
  EXPECT_NEAR(*x, 3.0 * std::cos(0.1), 1e-6);
  EXPECT_FLOAT_EQ(*in, 0.98f);
  uint32_t packed;
  const float f = *rgb;
  std::memcpy(&packed, &f, 4);
  EXPECT_EQ(packed, (255u << 16) | (10u << 8) | 1u);
}

TEST(RosiConversions, ValidityMaskKeepsTheImageLayout) {
  const rosi::RangeImage img = smallImage();  // 1 x 3, the middle cell without a return
  const auto mask = validityMask(img);
  ASSERT_EQ(mask.size(), 1u);
  EXPECT_EQ(mask[0], 0x05);  // cells 0 and 2
  EXPECT_EQ(toPointCloud2(img, "slave1/rosi", ros::Time(5.0)).width, 2u);
}

TEST(RosiConversions, CameraInfoToModel) {
  sensor_msgs::CameraInfo info;
  info.width = 1280;
  info.height = 960;
  info.K = {1100, 0, 640, 0, 1100, 480, 0, 0, 1};
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  rosi::CameraModel cam;
  std::string err;
  ASSERT_TRUE(cameraModelFromInfo(info, Eigen::Isometry3d::Identity(), &cam, &err)) << err;
  EXPECT_TRUE(cam.D.empty());  // all-zero distortion = none
  double u, v, z;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(0.1, -0.2, 2.0), &u, &v, &z));
  EXPECT_NEAR(u, 640 + 1100 * 0.05, 1e-9);
  EXPECT_NEAR(v, 480 - 1100 * 0.1, 1e-9);
  info.K[0] = 0.0;
  EXPECT_FALSE(cameraModelFromInfo(info, Eigen::Isometry3d::Identity(), &cam, &err));
  info.K[0] = 1100;
  info.width = 0;
  EXPECT_FALSE(cameraModelFromInfo(info, Eigen::Isometry3d::Identity(), &cam, &err));
  info.width = 1280;
  info.distortion_model = "fisheye";
  info.D = {0.1, 0, 0, 0};
  EXPECT_FALSE(cameraModelFromInfo(info, Eigen::Isometry3d::Identity(), &cam, &err));
  EXPECT_NE(err.find("fisheye"), std::string::npos);
}

TEST(RosiConversions, ObservationInRosiAndBaseFrames) {
  rosi::GeometricFeature f;
  f.landmark_class = 1;
  f.centre = Eigen::Vector3d(4.0, 1.0, 0.2);
  f.width = 1.0;
  f.height = 2.0;
  f.distance = std::hypot(4.0, 1.0);
  f.bbox = cv::Rect(10, 20, 30, 60);
  Eigen::Isometry3d base_from_rosi = Eigen::Isometry3d::Identity();
  base_from_rosi.translation() = Eigen::Vector3d(0.2, 0, 0.8);
  const auto o = toObservation(f, base_from_rosi, 0.005);
  EXPECT_EQ(o.landmark_class, 1);
  EXPECT_DOUBLE_EQ(o.point.x, 4.0);
  EXPECT_DOUBLE_EQ(o.point_base.x, 4.2);
  EXPECT_DOUBLE_EQ(o.point_base.z, 1.0);
  const double r = std::sqrt(4.2 * 4.2 + 1.0 + 1.0);
  EXPECT_NEAR(o.range, r, 1e-12);
  EXPECT_NEAR(o.bearing, std::atan2(1.0, 4.2), 1e-12);
  EXPECT_NEAR(o.elevation, std::asin(1.0 / r), 1e-12);
  EXPECT_GT(o.covariance[0], 0.0);
  EXPECT_EQ(o.covariance[1], 0.0);
  EXPECT_EQ(o.corners.size(), 4u);
  EXPECT_EQ(o.bbox_height, 60);
}

TEST(RosiConversions, MeshMarkerIsATriangleList) {
  rosi::RangeImage img = smallImage();
  rosi::Mesh mesh;
  mesh.triangles = {{0, 2, 0}};
  const auto m = toMeshMarker(img, mesh, "slave1/rosi", ros::Time(1.0));
  EXPECT_EQ(m.type, visualization_msgs::Marker::TRIANGLE_LIST);
  ASSERT_EQ(m.points.size(), 3u);
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_FLOAT_EQ(m.colors[1].r, 1.0f);
  EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
}
