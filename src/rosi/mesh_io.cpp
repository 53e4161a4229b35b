// PLY export of the scan-order mesh through PCL (the only PCL translation unit of coop_rosi).
#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "coop_mapping/rosi/triangulation.h"

namespace coop_mapping {
namespace rosi {

bool writePly(const std::string& path, const RangeImage& img, const Mesh& mesh,
              std::string* error) {
  if (mesh.triangles.empty()) {
    if (error) *error = "mesh has no triangles; nothing written to " + path;
    return false;
  }
  // Only the vertices the triangles use, renumbered.
  std::vector<int32_t> remap(img.size(), -1);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  pcl::PolygonMesh out;
  out.polygons.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    pcl::Vertices v;
    for (uint32_t k : t) {
      if (remap[k] < 0) {
        remap[k] = static_cast<int32_t>(cloud.size());
        pcl::PointXYZRGB p;
        p.x = img.points[k].x();
        p.y = img.points[k].y();
        p.z = img.points[k].z();
        p.r = img.rgb[k][0];
        p.g = img.rgb[k][1];
        p.b = img.rgb[k][2];
        cloud.push_back(p);
      }
      v.vertices.push_back(static_cast<uint32_t>(remap[k]));
    }
    out.polygons.push_back(v);
  }
  pcl::toPCLPointCloud2(cloud, out.cloud);
  if (pcl::io::savePLYFileBinary(path, out) != 0) {
    if (error) *error = "cannot write PLY file " + path;
    return false;
  }
  return true;
}

}  // namespace rosi
}  // namespace coop_mapping
