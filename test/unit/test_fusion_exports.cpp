// gtests: every export of the map fusion reads back with the standard readers (PCL's PCD and
// PLY loaders, OctoMap's .bt reader, map_server YAML) and holds the fused content.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/PolygonMesh.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>

#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/synthetic_room.h"

using namespace coop_mapping::fusion;

namespace {
Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

bool contains(const std::vector<std::string>& files, const std::string& path) {
  return std::find(files.begin(), files.end(), path) != files.end();
}
}  // namespace

TEST(FusionExports, AllFilesReadBack) {
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  SyntheticScanOptions so;
  so.lines = 100;
  so.points_per_line = 100;
  for (uint32_t k = 0; k < 2; ++k) {
    so.seed = k + 1;
    Scan s = syntheticScan(SyntheticRoom::standard(), pose(3.0 + 2.0 * k, 3.0, 1.0, 0.4 * k), so);
    s.source = "slave1";
    s.task_id = k;
    ASSERT_EQ(f.addScan(s).status, FuseStatus::FUSED);
  }
  OccupancyGrid2D g = SyntheticRoom::standard().floorPlan(0.1);
  f.setGrid("master1", g);
  g.origin_x += 3.0;
  f.setGrid("master2", g);
  ASSERT_EQ(f.gridCount(), 2u);

  const std::string dir = ::testing::TempDir() + "/fusion_exports";
  std::filesystem::remove_all(dir);
  ExportOptions eo;
  eo.ceiling_cut_height = 2.0;
  std::vector<std::string> files;
  std::string notes;
  ASSERT_TRUE(f.saveAll(dir, eo, &files, &notes)) << notes;
  EXPECT_TRUE(notes.empty()) << notes;
  for (const char* name : {"global_map.pcd", "global_map.ply", "global_map.bt", "global_mesh.ply",
                           "global_map_no_ceiling.pcd", "global_map_no_ceiling.ply",
                           "global_mesh_no_ceiling.ply", "grid.pgm", "grid.yaml"}) {
    EXPECT_TRUE(contains(files, dir + "/" + name)) << name;
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + name)) << name;
  }

  pcl::PointCloud<pcl::PointXYZRGB> pcd, ply, cut;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/global_map.pcd", pcd), 0);
  EXPECT_EQ(pcd.size(), f.pointCount());
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/global_map.ply", ply), 0);
  EXPECT_EQ(ply.size(), f.pointCount());
  // Colour survives: the floor is grey (120), the ceiling near white (245).
  size_t grey = 0;
  for (const auto& p : pcd)
    if (p.z < 0.02 && p.r == p.g && p.g == p.b && p.r > 100 && p.r < 140) ++grey;
  EXPECT_GT(grey, pcd.size() / 10);
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/global_map_no_ceiling.pcd", cut), 0);
  EXPECT_EQ(cut.size(), f.globalCloud(2.0).size());
  EXPECT_LT(cut.size(), pcd.size());
  for (const auto& p : cut) ASSERT_LE(p.z, 2.0f);

  octomap::OcTree tree(0.05);
  ASSERT_TRUE(tree.readBinary(dir + "/global_map.bt"));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  size_t occ = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    if (tree.isNodeOccupied(*it)) occ += size_t(1) << (3 * (tree.getTreeDepth() - it.getDepth()));
  EXPECT_EQ(occ, f.occupiedVoxelCount());
  EXPECT_GT(occ, 10000u);

  pcl::PolygonMesh mesh, mesh_cut;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/global_mesh.ply", mesh), 0);
  EXPECT_EQ(mesh.polygons.size(), f.meshTriangleCount());
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, f.globalMesh().vertices.size());
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/global_mesh_no_ceiling.ply", mesh_cut), 0);
  EXPECT_EQ(mesh_cut.polygons.size(), f.globalMesh(2.0).triangles.size());
  EXPECT_LT(mesh_cut.polygons.size(), mesh.polygons.size());

  OccupancyGrid2D back;
  std::string err;
  ASSERT_TRUE(loadMapServer(dir + "/grid.yaml", &back, &err)) << err;
  const OccupancyGrid2D merged = f.globalGrid();
  EXPECT_EQ(back.width, merged.width);
  EXPECT_EQ(back.height, merged.height);
  EXPECT_EQ(back.width, g.width + 30u);  // shifted by 3 m at 0.1 m
  EXPECT_EQ(back.data, merged.data);
}

TEST(FusionExports, EmptyMapWritesNothingAndSaysWhy) {
  MapFusion f;
  std::vector<std::string> files;
  std::string notes;
  EXPECT_FALSE(f.saveAll(::testing::TempDir() + "/fusion_empty", {}, &files, &notes));
  EXPECT_TRUE(files.empty());
  EXPECT_NE(notes.find("no scans fused"), std::string::npos);
  EXPECT_FALSE(f.saveAll("/proc/forbidden_dir", {}, &files, &notes));
  EXPECT_FALSE(notes.empty());
}
