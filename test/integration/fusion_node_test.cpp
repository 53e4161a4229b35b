// rostest of map_fusion: real ScanResult / OccupancyGrid messages in, the save service and
// the files it writes checked against the same fusion done in-process with the node's params.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/PolygonMesh.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <ros/ros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coop_mapping/SaveMap.h"
#include "coop_mapping/fusion/synthetic_room.h"
#include "coop_mapping/ros/fusion_conversions.h"

using namespace coop_mapping;

#include "coop_test/ros_wait.h"

namespace {

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

fusion::Scan scan(const Eigen::Isometry3d& p, const std::string& slave, uint32_t task) {
  fusion::SyntheticScanOptions o;
  o.lines = 100;
  o.points_per_line = 100;
  o.seed = task;
  fusion::Scan s = fusion::syntheticScan(fusion::SyntheticRoom::standard(), p, o);
  s.source = slave;
  s.task_id = task;
  return s;
}

ScanResult toMsg(const fusion::Scan& s) {
  ScanResult m;
  m.header.frame_id = "map";
  m.header.stamp = ros::Time::now();
  m.task_id = s.task_id;
  m.slave = s.source;
  m.master = s.master;
  m.cloud = cloudToMsg(s.points, s.source + "/rosi");
  m.cloud.width = s.width;
  m.cloud.height = s.height;
  m.cloud.row_step = s.width * m.cloud.point_step;
  m.cloud.is_dense = false;
  const Eigen::Quaterniond q(s.pose.linear());
  m.scan_pose.position.x = s.pose.translation().x();
  m.scan_pose.position.y = s.pose.translation().y();
  m.scan_pose.position.z = s.pose.translation().z();
  m.scan_pose.orientation.x = q.x();
  m.scan_pose.orientation.y = q.y();
  m.scan_pose.orientation.z = q.z();
  m.scan_pose.orientation.w = q.w();
  return m;
}

template <class Pred>
bool waitFor(Pred pred, double seconds) {
  return coop_test::waitFor(pred, seconds, 0.05);
}

}  // namespace

TEST(MapFusionNode, FusesEachTaskOnceIgnoresBadInputAndSaves) {
  ros::NodeHandle nh;
  auto m1 = nh.advertise<ScanResult>("/master1/scan_results", 10);
  auto m2 = nh.advertise<ScanResult>("/master2/scan_results", 10);
  auto g1 = nh.advertise<nav_msgs::OccupancyGrid>("/master1/grid", 1, true);
  auto g2 = nh.advertise<nav_msgs::OccupancyGrid>("/master2/grid", 1, true);
  uint32_t cloud_width = 0;
  nav_msgs::OccupancyGrid grid;
  auto cs = nh.subscribe<sensor_msgs::PointCloud2>(
      "/global_cloud", 1,
      [&](const sensor_msgs::PointCloud2::ConstPtr& c) { cloud_width = c->width; });
  auto gs = nh.subscribe<nav_msgs::OccupancyGrid>(
      "/global_grid", 1, [&](const nav_msgs::OccupancyGrid::ConstPtr& g) { grid = *g; });
  // rviz's displays of the growing model: the mesh and the occupied voxels (latched markers).
  size_t mesh_triangles = 0, voxel_cubes = 0;
  auto ms = nh.subscribe<visualization_msgs::MarkerArray>(
      "/mesh_markers", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& a) {
        mesh_triangles = 0;
        for (const auto& m : a->markers) mesh_triangles += m.points.size() / 3;
      });
  auto vs = nh.subscribe<visualization_msgs::MarkerArray>(
      "/occupied_voxels", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& a) {
        voxel_cubes = 0;
        for (const auto& m : a->markers) voxel_cubes += m.points.size();
      });
  double cut = 2.2;
  nh.param("/map_fusion/ceiling_cut_height", cut, cut);
  ASSERT_TRUE(waitFor([&] { return m1.getNumSubscribers() > 0 && m2.getNumSubscribers() > 0; }, 30))
      << "map_fusion did not subscribe";
  ASSERT_TRUE(ros::service::waitForService("/save", ros::Duration(30)));

  // The same fusion in-process, with the node's parameters.
  fusion::MapFusion expected(readFusionOptions(ros::NodeHandle("/map_fusion")));

  // Malformed input: logged and ignored.
  fusion::Scan a = scan(pose(3.0, 3.0, 1.0, 0.0), "slave1", 1);
  ScanResult bad = toMsg(a);
  bad.task_id = 100;
  bad.cloud = sensor_msgs::PointCloud2();
  m1.publish(bad);
  bad = toMsg(a);
  bad.task_id = 101;
  bad.scan_pose.position.x = std::nan("");
  m1.publish(bad);
  bad = toMsg(a);
  bad.task_id = 102;
  bad.scan_pose.orientation = geometry_msgs::Quaternion();
  m1.publish(bad);

  // Scan A, then A again (duplicate) and B (overlapping, 10 cm / 3 deg pose error).
  m1.publish(toMsg(a));
  ASSERT_EQ(expected.addScan(a).status, fusion::FuseStatus::FUSED);
  ASSERT_TRUE(waitFor([&] { return cloud_width == expected.pointCount(); }, 40))
      << cloud_width << " vs " << expected.pointCount();
  ASSERT_TRUE(
      waitFor([&] { return mesh_triangles == expected.globalMesh(cut).triangles.size(); }, 20))
      << mesh_triangles << " vs " << expected.globalMesh(cut).triangles.size();
  ASSERT_TRUE(waitFor([&] { return voxel_cubes == expected.occupiedVoxels(cut).size(); }, 20))
      << voxel_cubes << " vs " << expected.occupiedVoxels(cut).size();
  const size_t triangles_a = mesh_triangles, voxels_a = voxel_cubes;
  EXPECT_GT(triangles_a, 0u);
  fusion::Scan b =
      scan(pose(5.0, 2.6, 1.1, 0.6), "slave2", 1);  // same task id, another master's task
  b.pose.translation() += Eigen::Vector3d(0.06, -0.07, 0.0387);
  b.pose.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.2, -0.3, 1).normalized())
                        .toRotationMatrix() *
                    b.pose.linear();
  m1.publish(toMsg(a));
  // After a takeover: slave2 scans master1's task 1 again and master2 relays it; the scan names
  // its owner (ScanResult.master), so it is the same task as A (relayed by master1, which the
  // node takes as A's owner): not fused again. Sent before B on the same topic (FIFO).
  fusion::Scan rescan = scan(pose(4.0, 3.4, 1.0, -0.5), "slave2", 1);
  rescan.master = "master1";
  m2.publish(toMsg(rescan));
  m2.publish(toMsg(b));
  const auto rb = expected.addScan(b);
  ASSERT_EQ(rb.status, fusion::FuseStatus::FUSED);
  EXPECT_TRUE(rb.registration.accepted) << rb.registration.message;
  ASSERT_GT(expected.pointCount(), cloud_width);
  ASSERT_TRUE(waitFor([&] { return cloud_width == expected.pointCount(); }, 40))
      << cloud_width << " vs " << expected.pointCount();
  // The model grows in rviz after every fused scan.
  ASSERT_TRUE(
      waitFor([&] { return mesh_triangles == expected.globalMesh(cut).triangles.size(); }, 20))
      << mesh_triangles << " vs " << expected.globalMesh(cut).triangles.size();
  EXPECT_GT(mesh_triangles, triangles_a);
  ASSERT_TRUE(waitFor([&] { return voxel_cubes == expected.occupiedVoxels(cut).size(); }, 20))
      << voxel_cubes << " vs " << expected.occupiedVoxels(cut).size();
  EXPECT_GT(voxel_cubes, voxels_a);

  // Grids of both masters (the second shifted by 3 m).
  fusion::OccupancyGrid2D fg = fusion::SyntheticRoom::standard().floorPlan(0.1);
  g1.publish(gridToMsg(fg, "map"));
  expected.setGrid("/master1/grid", fg);
  fg.origin_x += 3.0;
  g2.publish(gridToMsg(fg, "map"));
  expected.setGrid("/master2/grid", fg);
  const auto merged = expected.globalGrid();
  ASSERT_TRUE(waitFor([&] { return grid.info.width == merged.width; }, 20)) << grid.info.width;
  EXPECT_EQ(grid.info.height, merged.height);
  EXPECT_EQ(std::vector<int8_t>(grid.data.begin(), grid.data.end()), merged.data);

  // Save and read everything back.
  const std::string dir = "/tmp/coop_mapping_fusion_rostest_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  SaveMap srv;
  srv.request.path = dir;
  ASSERT_TRUE(ros::service::call("/save", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.files.size(), 10u) << srv.response.message;
  for (const char* f : {"global_map.pcd", "global_map.ply", "global_map.bt", "global_mesh.ply",
                        "global_map_no_ceiling.pcd", "global_map_no_ceiling.ply",
                        "global_mesh_no_ceiling.ply", "grid.pgm", "grid.yaml", "fusion_stats.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;

  pcl::PointCloud<pcl::PointXYZRGB> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/global_map.pcd", pcd), 0);
  EXPECT_EQ(pcd.size(), expected.pointCount());
  octomap::OcTree tree(0.05);
  ASSERT_TRUE(tree.readBinary(dir + "/global_map.bt"));
  size_t occ = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    if (tree.isNodeOccupied(*it)) occ += size_t(1) << (3 * (tree.getTreeDepth() - it.getDepth()));
  EXPECT_EQ(occ, expected.occupiedVoxelCount());
  pcl::PolygonMesh mesh;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/global_mesh.ply", mesh), 0);
  // A duplicate fused twice would have doubled scan A's triangles.
  EXPECT_EQ(mesh.polygons.size(), expected.meshTriangleCount());
  fusion::OccupancyGrid2D back;
  std::string err;
  ASSERT_TRUE(fusion::loadMapServer(dir + "/grid.yaml", &back, &err)) << err;
  EXPECT_EQ(back.width, merged.width);

  std::ifstream js(dir + "/fusion_stats.json");
  const nlohmann::json stats = nlohmann::json::parse(js);
  EXPECT_EQ(stats["scans_fused"].get<int>(), 2);
  EXPECT_EQ(stats["scans_duplicate"].get<int>(), 2);  // A again, A re-scanned after a takeover
  EXPECT_EQ(stats["scans_rejected"].get<int>(), 3);
  EXPECT_EQ(stats["fused_points"].get<size_t>(), expected.pointCount());
  std::filesystem::remove_all(dir);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fusion_node_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
