// Message conversions of the map_fusion node (see fusion_conversions.h).
#include "coop_mapping/ros/fusion_conversions.h"

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {

namespace {
const sensor_msgs::PointField* findField(const sensor_msgs::PointCloud2& c, const std::string& n) {
  for (const auto& f : c.fields)
    if (f.name == n) return &f;
  return nullptr;
}
}  // namespace

bool scanFromMsg(const ScanResult& msg, fusion::Scan* scan, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const auto& c = msg.cloud;
  const auto& p = msg.scan_pose;
  const double qn =
      std::sqrt(p.orientation.x * p.orientation.x + p.orientation.y * p.orientation.y +
                p.orientation.z * p.orientation.z + p.orientation.w * p.orientation.w);
  if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y) ||
      !std::isfinite(p.position.z) || !std::isfinite(qn))
    return fail("scan_pose is not finite");
  if (std::abs(qn - 1.0) > 1e-2) return fail("scan_pose orientation is not a unit quaternion");
  const size_t n = static_cast<size_t>(c.width) * c.height;
  if (n == 0) return fail("cloud is empty");
  for (const char* name : {"x", "y", "z"}) {
    const auto* f = findField(c, name);
    if (!f) return fail(std::string("cloud has no '") + name + "' field");
    if (f->datatype != sensor_msgs::PointField::FLOAT32)
      return fail(std::string("cloud field '") + name + "' is not float32");
  }
  if (c.point_step == 0 || c.row_step < static_cast<size_t>(c.width) * c.point_step ||
      c.data.size() < static_cast<size_t>(c.row_step) * c.height)
    return fail("cloud data size does not match width/height/point_step/row_step");
  for (const auto& f : c.fields)
    if (f.offset + 4 > c.point_step) return fail("cloud field '" + f.name + "' exceeds point_step");

  scan->source = msg.slave;
  scan->master = msg.master;
  scan->task_id = msg.task_id;
  Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  q.normalize();
  scan->pose = Eigen::Isometry3d::Identity();
  scan->pose.linear() = q.toRotationMatrix();
  scan->pose.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  scan->width = c.width;
  scan->height = c.height;
  scan->triangles.clear();
  scan->points.assign(n, fusion::ColoredPoint());

  const auto* rgb = findField(c, "rgb");
  if (!rgb) rgb = findField(c, "rgba");
  const auto* inten = findField(c, "intensity");
  const bool has_int = inten && inten->datatype == sensor_msgs::PointField::FLOAT32;
  sensor_msgs::PointCloud2ConstIterator<float> ix(c, "x"), iy(c, "y"), iz(c, "z");
  size_t i = 0;
  for (; ix != ix.end(); ++ix, ++iy, ++iz, ++i) {
    auto& q = scan->points[i];
    q.x = *ix;
    q.y = *iy;
    q.z = *iz;
  }
  if (rgb) {
    // Packed as b, g, r(, a) bytes whether the field is declared float32 or uint32.
    sensor_msgs::PointCloud2ConstIterator<uint8_t> ic(c, rgb->name);
    for (i = 0; ic != ic.end(); ++ic, ++i) {
      scan->points[i].b = ic[0];
      scan->points[i].g = ic[1];
      scan->points[i].r = ic[2];
    }
  }
  if (has_int) {
    sensor_msgs::PointCloud2ConstIterator<float> ii(c, "intensity");
    for (i = 0; ii != ii.end(); ++ii, ++i) scan->points[i].intensity = *ii;
    if (!rgb) {
      // No colour: grey from the remission (normalised to its maximum).
      float mx = 0.f;
      for (const auto& q : scan->points)
        if (std::isfinite(q.intensity)) mx = std::max(mx, q.intensity);
      for (auto& q : scan->points) {
        const float v = mx > 0 && std::isfinite(q.intensity) ? q.intensity / mx : 0.8f;
        q.r = q.g = q.b = static_cast<uint8_t>(std::lround(40 + 215 * std::clamp(v, 0.f, 1.f)));
      }
    }
  }
  if (!msg.image_mask.empty()) {
    // A dense cloud with its range-image layout: the organized image back (Fig. 6.28 mesh).
    if (c.height != 1) return fail("image_mask given for an organized cloud (height > 1)");
    std::vector<fusion::ColoredPoint> organized;
    std::string why;
    if (!fusion::organizeScan(scan->points, msg.image_width, msg.image_height, msg.image_mask,
                              &organized, &why))
      return fail(why);
    scan->points = std::move(organized);
    scan->width = msg.image_width;
    scan->height = msg.image_height;
  }
  return true;
}

bool gridFromMsg(const nav_msgs::OccupancyGrid& msg, fusion::OccupancyGrid2D* grid,
                 std::string* error) {
  const auto& info = msg.info;
  const auto& o = info.origin.orientation;
  const double yaw = tf2::getYaw(o);
  if (!(info.resolution > 0) || !std::isfinite(info.resolution)) {
    if (error) *error = "grid resolution is not positive";
    return false;
  }
  if (!std::isfinite(yaw) || std::abs(yaw) > 1e-3) {
    if (error) *error = "grid origin is rotated (only yaw 0 is supported)";
    return false;
  }
  if (info.width == 0 || info.height == 0 ||
      msg.data.size() != static_cast<size_t>(info.width) * info.height) {
    if (error) *error = "grid data size does not match width x height";
    return false;
  }
  grid->resolution = info.resolution;
  grid->origin_x = info.origin.position.x;
  grid->origin_y = info.origin.position.y;
  grid->width = info.width;
  grid->height = info.height;
  grid->data.assign(msg.data.begin(), msg.data.end());
  return true;
}

nav_msgs::OccupancyGrid gridToMsg(const fusion::OccupancyGrid2D& grid, const std::string& frame) {
  nav_msgs::OccupancyGrid m;
  m.header.frame_id = frame;
  m.info.resolution = static_cast<float>(grid.resolution);
  m.info.width = grid.width;
  m.info.height = grid.height;
  m.info.origin.position.x = grid.origin_x;
  m.info.origin.position.y = grid.origin_y;
  m.info.origin.orientation.w = 1.0;
  m.data.assign(grid.data.begin(), grid.data.end());
  return m;
}

sensor_msgs::PointCloud2 cloudToMsg(const std::vector<fusion::ColoredPoint>& points,
                                    const std::string& frame) {
  sensor_msgs::PointCloud2 m;
  m.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier mod(m);
  mod.setPointCloud2Fields(
      5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "rgb", 1, sensor_msgs::PointField::FLOAT32, "intensity", 1,
      sensor_msgs::PointField::FLOAT32);
  mod.resize(points.size());
  m.height = 1;
  m.width = static_cast<uint32_t>(points.size());
  m.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> ix(m, "x"), iy(m, "y"), iz(m, "z"), ii(m, "intensity");
  sensor_msgs::PointCloud2Iterator<uint8_t> ic(m, "rgb");
  for (const auto& p : points) {
    *ix = p.x;
    *iy = p.y;
    *iz = p.z;
    *ii = p.intensity;
    ic[0] = p.b;
    ic[1] = p.g;
    ic[2] = p.r;
    ic[3] = 255;
    ++ix, ++iy, ++iz, ++ii, ++ic;
  }
  return m;
}

namespace {
std_msgs::ColorRGBA heightColor(double z, double z0, double z1) {
  // HSV hue from blue (low) to red (high), as octomap_server's height colouring.
  const double h = (1.0 - std::clamp((z - z0) / std::max(1e-6, z1 - z0), 0.0, 1.0)) * 0.66;
  const double hh = h * 6.0;
  const int i = static_cast<int>(std::floor(hh)) % 6;
  const double f = hh - std::floor(hh);
  double r = 0, g = 0, b = 0;
  switch (i) {
    case 0:
      r = 1;
      g = f;
      break;
    case 1:
      r = 1 - f;
      g = 1;
      break;
    case 2:
      g = 1;
      b = f;
      break;
    case 3:
      g = 1 - f;
      b = 1;
      break;
    case 4:
      r = f;
      b = 1;
      break;
    default:
      r = 1;
      b = 1 - f;
      break;
  }
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = 1.0f;
  return c;
}
}  // namespace

visualization_msgs::MarkerArray voxelMarkers(const std::vector<fusion::Voxel>& voxels,
                                             const std::string& frame, const std::string& ns) {
  visualization_msgs::MarkerArray arr;
  double z0 = std::numeric_limits<double>::infinity(), z1 = -z0;
  for (const auto& v : voxels) {
    z0 = std::min(z0, static_cast<double>(v.center.z()));
    z1 = std::max(z1, static_cast<double>(v.center.z()));
  }
  std::vector<float> sizes;
  for (const auto& v : voxels)
    if (std::find(sizes.begin(), sizes.end(), v.size) == sizes.end()) sizes.push_back(v.size);
  std::sort(sizes.begin(), sizes.end());
  for (size_t k = 0; k < sizes.size(); ++k) {
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.ns = ns;
    m.id = static_cast<int>(k);
    m.type = visualization_msgs::Marker::CUBE_LIST;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = sizes[k];
    m.color.a = 1.0f;
    for (const auto& v : voxels) {
      if (v.size != sizes[k]) continue;
      geometry_msgs::Point p;
      p.x = v.center.x();
      p.y = v.center.y();
      p.z = v.center.z();
      m.points.push_back(p);
      m.colors.push_back(heightColor(p.z, z0, z1));
    }
    arr.markers.push_back(m);
  }
  if (arr.markers.empty()) {
    // An explicit DELETEALL so rviz drops stale cubes.
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.ns = ns;
    m.action = visualization_msgs::Marker::DELETEALL;
    arr.markers.push_back(m);
  }
  return arr;
}

visualization_msgs::MarkerArray meshMarkers(const fusion::TriangleMesh& mesh,
                                            const std::string& frame, size_t max_triangles) {
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.ns = "global_mesh";
  m.id = 0;
  m.type = visualization_msgs::Marker::TRIANGLE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = m.color.g = m.color.b = m.color.a = 1.0f;
  const size_t n = mesh.triangles.size();
  const size_t stride =
      max_triangles > 0 && n > max_triangles ? (n + max_triangles - 1) / max_triangles : 1;
  for (size_t t = 0; t < n; t += stride) {
    for (uint32_t vi : mesh.triangles[t]) {
      const auto& v = mesh.vertices[vi];
      geometry_msgs::Point p;
      p.x = v.x;
      p.y = v.y;
      p.z = v.z;
      m.points.push_back(p);
      std_msgs::ColorRGBA c;
      c.r = v.r / 255.0f;
      c.g = v.g / 255.0f;
      c.b = v.b / 255.0f;
      c.a = 1.0f;
      m.colors.push_back(c);
    }
  }
  if (m.points.empty()) m.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(m);
  return arr;
}

fusion::FusionOptions readFusionOptions(const ros::NodeHandle& pnh) {
  fusion::FusionOptions o;
  pnh.param("octomap_resolution", o.octomap_resolution, o.octomap_resolution);
  pnh.param("cloud_voxel", o.cloud_voxel, o.cloud_voxel);
  pnh.param("registration", o.registration, o.registration);
  pnh.param("build_mesh", o.build_mesh, o.build_mesh);
  pnh.param("mesh_max_edge", o.mesh_max_edge, o.mesh_max_edge);
  pnh.param("mesh_jump_base", o.organized_mesh.jump_base, o.organized_mesh.jump_base);
  pnh.param("mesh_jump_factor", o.organized_mesh.jump_factor, o.organized_mesh.jump_factor);
  pnh.param("mesh_voxel", o.mesh_voxel, o.mesh_voxel);
  int min_points = static_cast<int>(o.min_points);
  pnh.param("min_points", min_points, min_points);
  o.min_points = static_cast<size_t>(std::max(1, min_points));
  auto& r = o.registration_options;
  const std::string method =
      pnh.param<std::string>("registration_method", fusion::registrationMethodName(r.method));
  if (const auto m = fusion::parseRegistrationMethod(method))
    r.method = *m;
  else
    ROS_ERROR(
        "map_fusion: ~registration_method must be gicp, point_to_plane or point_to_point, "
        "not '%s'; using %s",
        method.c_str(), fusion::registrationMethodName(r.method));
  pnh.param("registration_coarse_voxel", r.coarse_voxel, r.coarse_voxel);
  pnh.param("registration_fine_voxel", r.fine_voxel, r.fine_voxel);
  pnh.param("registration_coarse_max_correspondence", r.coarse_max_correspondence,
            r.coarse_max_correspondence);
  pnh.param("registration_fine_max_correspondence", r.fine_max_correspondence,
            r.fine_max_correspondence);
  pnh.param("registration_coarse_max_iterations", r.coarse_max_iterations, r.coarse_max_iterations);
  pnh.param("registration_fine_max_iterations", r.fine_max_iterations, r.fine_max_iterations);
  pnh.param("registration_max_translation", r.max_translation, r.max_translation);
  pnh.param("registration_max_rotation", r.max_rotation_rad, r.max_rotation_rad);
  pnh.param("registration_min_overlap", r.min_overlap, r.min_overlap);
  pnh.param("registration_min_observability", r.min_observability, r.min_observability);
  pnh.param("registration_min_improvement", r.min_improvement, r.min_improvement);
  auto& ins = o.insert_options;
  pnh.param("octomap_max_range", ins.max_range, ins.max_range);
  pnh.param("octomap_max_free_range", ins.max_free_range, ins.max_free_range);
  pnh.param("octomap_threads", ins.threads, ins.threads);
  return o;
}

}  // namespace coop_mapping
