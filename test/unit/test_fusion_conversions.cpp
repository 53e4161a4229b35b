// gtests of the map_fusion message conversions (no ROS master needed).
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/ros/fusion_conversions.h"

using namespace coop_mapping;

namespace {
ScanResult scanMsg() {
  std::vector<fusion::ColoredPoint> pts(6);
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i].x = 1.0f + i;
    pts[i].y = -0.5f * i;
    pts[i].z = 0.25f;
    pts[i].r = static_cast<uint8_t>(10 * i);
    pts[i].g = 100;
    pts[i].b = 200;
    pts[i].intensity = 0.1f * i;
  }
  ScanResult m;
  m.task_id = 4;
  m.slave = "slave2";
  m.cloud = cloudToMsg(pts, "slave2/rosi");
  m.cloud.height = 2;  // organized 3 x 2
  m.cloud.width = 3;
  m.cloud.row_step = 3 * m.cloud.point_step;
  m.scan_pose.position.x = 1.0;
  m.scan_pose.orientation.z = std::sin(0.25);
  m.scan_pose.orientation.w = std::cos(0.25);
  return m;
}
}  // namespace

TEST(FusionConversions, ScanResultToScan) {
  fusion::Scan s;
  std::string err;
  ASSERT_TRUE(scanFromMsg(scanMsg(), &s, &err)) << err;
  EXPECT_EQ(s.source, "slave2");
  EXPECT_EQ(s.task_id, 4u);
  EXPECT_EQ(s.width, 3u);
  EXPECT_EQ(s.height, 2u);
  ASSERT_EQ(s.points.size(), 6u);
  EXPECT_FLOAT_EQ(s.points[5].x, 6.0f);
  EXPECT_EQ(s.points[3].r, 30);
  EXPECT_EQ(s.points[3].g, 100);
  EXPECT_EQ(s.points[3].b, 200);
  EXPECT_NEAR(s.points[2].intensity, 0.2f, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(s.pose.linear()).angle(), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(s.pose.translation().x(), 1.0);
}

TEST(FusionConversions, DenseCloudWithImageMaskIsOrganized) {
  // rosi_capture's form: the 6 valid points of a 3 x 3 range image (cells 0-3, 5, 8 valid).
  ScanResult m = scanMsg();
  m.cloud.height = 1;
  m.cloud.width = 6;
  m.cloud.row_step = 6 * m.cloud.point_step;
  m.image_width = 3;
  m.image_height = 3;
  m.image_mask = {0x2f, 0x01};  // bits 0, 1, 2, 3, 5 and 8
  fusion::Scan s;
  std::string err;
  ASSERT_TRUE(scanFromMsg(m, &s, &err)) << err;
  EXPECT_EQ(s.width, 3u);
  EXPECT_EQ(s.height, 3u);
  ASSERT_EQ(s.points.size(), 9u);
  EXPECT_FLOAT_EQ(s.points[3].x, 4.0f);
  EXPECT_FALSE(s.points[4].finite());
  EXPECT_FLOAT_EQ(s.points[5].x, 5.0f);
  EXPECT_EQ(s.points[5].r, 40);  // colour travels with its point
  EXPECT_FALSE(s.points[7].finite());
  EXPECT_FLOAT_EQ(s.points[8].x, 6.0f);

  // A mask that does not match the cloud: one clear reason, nothing fused.
  m.image_mask = {0x2f, 0x03};
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("marks 7 cells"), std::string::npos) << err;
  m.image_mask = {0x2f};
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("image_mask has 1 bytes"), std::string::npos) << err;
  // A mask with an organized cloud is contradictory.
  m = scanMsg();
  m.image_width = 3;
  m.image_height = 2;
  m.image_mask = {0x3f};
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("organized"), std::string::npos) << err;
}

TEST(FusionConversions, MalformedScansRejectedWithReason) {
  fusion::Scan s;
  std::string err;
  ScanResult m = scanMsg();
  m.scan_pose.position.y = std::nan("");
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("not finite"), std::string::npos);

  m = scanMsg();
  m.scan_pose.orientation = geometry_msgs::Quaternion();  // all zero: a missing field
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("quaternion"), std::string::npos);

  m = scanMsg();
  m.cloud.fields.erase(m.cloud.fields.begin());  // no x
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("'x'"), std::string::npos);

  m = scanMsg();
  m.cloud.data.resize(10);
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("size"), std::string::npos);

  m = scanMsg();
  m.cloud = sensor_msgs::PointCloud2();
  EXPECT_FALSE(scanFromMsg(m, &s, &err));
  EXPECT_NE(err.find("empty"), std::string::npos);
}

TEST(FusionConversions, GridRoundTripAndRotatedGridRejected) {
  fusion::OccupancyGrid2D g;
  g.resolution = 0.1;
  g.origin_x = -2.0;
  g.origin_y = 1.0;
  g.width = 3;
  g.height = 2;
  g.data = {-1, 0, 100, 50, 0, 0};
  fusion::OccupancyGrid2D back;
  std::string err;
  nav_msgs::OccupancyGrid m = gridToMsg(g, "map");
  ASSERT_TRUE(gridFromMsg(m, &back, &err)) << err;
  EXPECT_EQ(back.data, g.data);
  EXPECT_DOUBLE_EQ(back.origin_x, -2.0);
  EXPECT_NEAR(back.resolution, 0.1, 1e-7);
  m.info.origin.orientation.z = std::sin(0.3);
  m.info.origin.orientation.w = std::cos(0.3);
  EXPECT_FALSE(gridFromMsg(m, &back, &err));
  EXPECT_NE(err.find("rotated"), std::string::npos);
  m = gridToMsg(g, "map");
  m.data.pop_back();
  EXPECT_FALSE(gridFromMsg(m, &back, &err));
}

TEST(FusionConversions, Markers) {
  std::vector<fusion::Voxel> v = {{Eigen::Vector3f(0, 0, 0), 0.05f},
                                  {Eigen::Vector3f(1, 0, 2), 0.05f},
                                  {Eigen::Vector3f(0, 1, 1), 0.1f}};
  const auto arr = voxelMarkers(v, "map", "occupied_voxels");
  ASSERT_EQ(arr.markers.size(), 2u);  // one CUBE_LIST per voxel size
  EXPECT_EQ(arr.markers[0].type, visualization_msgs::Marker::CUBE_LIST);
  EXPECT_EQ(arr.markers[0].points.size(), 2u);
  EXPECT_FLOAT_EQ(arr.markers[1].scale.x, 0.1f);
  EXPECT_EQ(arr.markers[0].header.frame_id, "map");
  EXPECT_EQ(voxelMarkers({}, "map", "x").markers[0].action, visualization_msgs::Marker::DELETEALL);

  fusion::TriangleMesh mesh;
  mesh.vertices.resize(4);
  for (int i = 0; i < 100; ++i) mesh.triangles.push_back({0, 1, 2});
  const auto mm = meshMarkers(mesh, "map", 10);
  ASSERT_EQ(mm.markers.size(), 1u);
  EXPECT_EQ(mm.markers[0].type, visualization_msgs::Marker::TRIANGLE_LIST);
  EXPECT_EQ(mm.markers[0].points.size(), 30u);
  EXPECT_EQ(mm.markers[0].colors.size(), 30u);
}
