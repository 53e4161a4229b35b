// Scan-order triangulation (thesis 6.5.3, Fig. 6.28): consistent normals on a plane, no
// triangle across a depth step, PLY and marker export.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "coop_mapping/rosi/synthetic_scene.h"
#include "coop_mapping/rosi/triangulation.h"

using namespace coop_mapping::rosi;

namespace {

RangeImage scanOf(const SyntheticScene& scene, double noise = 0.0) {
  ScanSpec spec;
  spec.noise_sigma = noise;
  RangeImage img;
  std::string err;
  EXPECT_TRUE(assembleRangeImage(scene.scan(spec), GeometryConfig(), &img, nullptr, &err)) << err;
  return img;
}

double area(const RangeImage& img, const std::array<uint32_t, 3>& t) {
  return 0.5 * triangleNormal(img, t).norm();
}

}  // namespace

TEST(RosiTriangulation, PlaneGivesConsistentNormalsFacingTheScanner) {
  SyntheticScene scene;  // a big wall 3 m ahead fills the whole 100 deg cone
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.translation() = Eigen::Vector3d(3.1, 0, 0);
  scene.addBox(wall, {0.2, 40, 40}, {200, 200, 200});
  const RangeImage img = scanOf(scene);
  const Mesh mesh = triangulate(img, TriangulationConfig());
  const size_t quads = static_cast<size_t>(img.rows - 1) * (img.cols - 1);
  EXPECT_EQ(mesh.triangles.size(), 2 * quads);  // a plane: every quad, both triangles
  size_t checked = 0, facing = 0, left_half = 0, right_half = 0;
  for (const auto& t : mesh.triangles) {
    if (area(img, t) < 1e-7) continue;  // near the axis all lines meet in one point
    const Eigen::Vector3f n = triangleNormal(img, t).normalized();
    const Eigen::Vector3f centre = (img.points[t[0]] + img.points[t[1]] + img.points[t[2]]) / 3;
    ++checked;
    if (n.dot(-centre.normalized()) > 0.0f) ++facing;  // towards the scanner at the origin
    EXPECT_GT(-n.x(), 0.9f);                           // the wall's normal is -x
    ((t[0] % img.cols) < static_cast<uint32_t>(img.cols / 2) ? left_half : right_half)++;
  }
  EXPECT_GT(checked, quads);
  EXPECT_EQ(facing, checked);  // both sides of the middle point k: the order swap works
  EXPECT_GT(left_half, quads / 2);
  EXPECT_GT(right_half, quads / 2);
}

TEST(RosiTriangulation, NoTriangleAcrossADepthStep) {
  SyntheticScene scene;  // left half of the view at 3 m, right half at 4 m (a 1 m step)
  Eigen::Isometry3d near = Eigen::Isometry3d::Identity(), far = near;
  near.translation() = Eigen::Vector3d(3.1, 10.0, 0);
  far.translation() = Eigen::Vector3d(4.1, 0, 0);
  scene.addBox(near, {0.2, 20, 40}, {200, 200, 200});
  scene.addBox(far, {0.2, 40, 40}, {100, 100, 100});
  const RangeImage img = scanOf(scene, 0.002);
  const Mesh mesh = triangulate(img, TriangulationConfig());
  ASSERT_GT(mesh.triangles.size(), 40000u);
  size_t near_tris = 0, far_tris = 0;
  for (const auto& t : mesh.triangles) {
    int on_near = 0;
    for (uint32_t k : t) on_near += img.points[k].x() < 3.5f;
    EXPECT_TRUE(on_near == 0 || on_near == 3)
        << "triangle bridges the step: " << img.points[t[0]].transpose() << " / "
        << img.points[t[1]].transpose() << " / " << img.points[t[2]].transpose();
    (on_near ? near_tris : far_tris)++;
  }
  EXPECT_GT(near_tris, 10000u);
  EXPECT_GT(far_tris, 10000u);
}

TEST(RosiTriangulation, ThresholdGrowsWithDistance) {
  // A 0.3 m step at 1.5 m is a jump; 0.3 m range difference between neighbours at 6 m on an
  // oblique surface is not (0.05 + 0.10 * 6 = 0.65 m).
  RangeImage img;
  img.rows = 2;
  img.cols = 2;
  img.col_alpha = {0.1f, 0.1025f};
  img.row_beta = {0.0, 0.026};
  img.points.assign(4, Eigen::Vector3f(1, 0.1f, 0));
  img.valid.assign(4, 1);
  img.rgb.assign(4, {0, 0, 0});
  img.ranges = {1.5f, 1.8f, 1.5f, 1.8f};
  EXPECT_EQ(triangulate(img, TriangulationConfig()).triangles.size(), 0u);
  img.ranges = {6.0f, 6.3f, 6.0f, 6.3f};
  EXPECT_EQ(triangulate(img, TriangulationConfig()).triangles.size(), 2u);
}

TEST(RosiTriangulation, ExportsPlyAndTriangleList) {
  SyntheticScene scene;
  scene.addRoom({-6, -5, -0.8}, {8, 5, 2.2}, {200, 180, 160});
  RangeImage img = scanOf(scene);
  const Mesh mesh = triangulate(img, TriangulationConfig());
  ASSERT_GT(mesh.triangles.size(), 80000u);
  std::vector<Eigen::Vector3f> v, c;
  triangleListData(img, mesh, &v, &c);
  EXPECT_EQ(v.size(), 3 * mesh.triangles.size());
  EXPECT_EQ(c.size(), v.size());
  const std::string path = testing::TempDir() + "rosi_mesh_test.ply";
  std::string err;
  ASSERT_TRUE(writePly(path, img, mesh, &err)) << err;
  std::ifstream in(path, std::ios::binary);
  std::string header, line;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("element face " + std::to_string(mesh.triangles.size())), std::string::npos)
      << header;
  EXPECT_NE(header.find("element vertex"), std::string::npos);
  std::remove(path.c_str());
  EXPECT_FALSE(writePly("/nonexistent_dir/x.ply", img, mesh, &err));
  EXPECT_FALSE(err.empty());
}
