// Meshing of unorganized single-viewpoint scans (rosi_capture sends dense clouds without the
// range-image layout): PCL's greedy projection triangulation on a voxel-downsampled copy,
// normals oriented towards the sensor origin.
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <cmath>

#include "coop_mapping/fusion/scan.h"

namespace coop_mapping {
namespace fusion {

TriangleMesh triangulateUnorganized(const std::vector<ColoredPoint>& points, double voxel,
                                    double max_edge) {
  TriangleMesh mesh;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr raw(new pcl::PointCloud<pcl::PointXYZRGB>);
  raw->reserve(points.size());
  for (const auto& p : points) {
    if (!p.finite()) continue;
    pcl::PointXYZRGB q(p.r, p.g, p.b);
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    raw->push_back(q);
  }
  if (raw->size() < 10) return mesh;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
  if (voxel > 0) {
    pcl::VoxelGrid<pcl::PointXYZRGB> vg;
    vg.setInputCloud(raw);
    vg.setLeafSize(static_cast<float>(voxel), static_cast<float>(voxel), static_cast<float>(voxel));
    vg.filter(*cloud);
  } else {
    cloud = raw;
  }
  if (cloud->size() < 10) return mesh;

  pcl::search::KdTree<pcl::PointXYZRGB>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZRGB>);
  pcl::NormalEstimation<pcl::PointXYZRGB, pcl::Normal> ne;
  pcl::PointCloud<pcl::Normal> normals;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(16);
  ne.setViewPoint(0.f, 0.f, 0.f);  // sensor frame: normals face the scanner
  ne.compute(normals);
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr with(new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  pcl::concatenateFields(*cloud, normals, *with);
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr clean(new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  for (const auto& p : with->points)
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
      clean->push_back(p);
  if (clean->size() < 10) return mesh;

  pcl::search::KdTree<pcl::PointXYZRGBNormal>::Ptr tree2(
      new pcl::search::KdTree<pcl::PointXYZRGBNormal>);
  tree2->setInputCloud(clean);
  pcl::GreedyProjectionTriangulation<pcl::PointXYZRGBNormal> gp3;
  gp3.setSearchRadius(max_edge);
  gp3.setMu(2.5);
  gp3.setMaximumNearestNeighbors(60);
  gp3.setMaximumSurfaceAngle(M_PI / 4);
  gp3.setMinimumAngle(M_PI / 18);
  gp3.setMaximumAngle(2 * M_PI / 3);
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(clean);
  gp3.setSearchMethod(tree2);
  std::vector<pcl::Vertices> polygons;
  gp3.reconstruct(polygons);

  mesh.vertices.reserve(clean->size());
  for (const auto& p : clean->points) {
    ColoredPoint c;
    c.x = p.x;
    c.y = p.y;
    c.z = p.z;
    c.r = p.r;
    c.g = p.g;
    c.b = p.b;
    mesh.vertices.push_back(c);
  }
  for (const auto& v : polygons)
    if (v.vertices.size() == 3)
      mesh.triangles.push_back({static_cast<uint32_t>(v.vertices[0]),
                                static_cast<uint32_t>(v.vertices[1]),
                                static_cast<uint32_t>(v.vertices[2])});
  return mesh;
}

}  // namespace fusion
}  // namespace coop_mapping
