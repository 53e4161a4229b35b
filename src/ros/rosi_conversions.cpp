// Conversions between ROS messages and the rosi library; see rosi_conversions.h.
#include "coop_mapping/ros/rosi_conversions.h"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>

namespace coop_mapping {

rosi::LineData fromMsg(const coop_mapping::RosiLine& msg) {
  rosi::LineData l;
  l.scan_id = msg.scan_id;
  l.line_index = msg.line_index;
  l.stamp = msg.header.stamp.toSec();
  l.rotation_angle = msg.rotation_angle;
  l.rotation_speed = msg.rotation_speed;
  l.line_duration = msg.line_duration;
  l.angle_min = msg.angle_min;
  l.angle_increment = msg.angle_increment;
  l.range_max = msg.range_max;
  l.ranges = msg.ranges;
  l.intensities = msg.intensities;
  return l;
}

sensor_msgs::PointCloud2 toPointCloud2(const rosi::RangeImage& img, const std::string& frame,
                                       const ros::Time& stamp) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = frame;
  cloud.header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier mod(cloud);
  mod.setPointCloud2Fields(
      5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32, "rgb", 1,
      sensor_msgs::PointField::FLOAT32);
  const size_t n = img.validCount();
  mod.resize(n);  // height 1, width n, dense
  cloud.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  sensor_msgs::PointCloud2Iterator<float> in(cloud, "intensity"), rgb(cloud, "rgb");
  for (size_t k = 0; k < img.size(); ++k) {
    if (!img.valid[k]) continue;
    *x = img.points[k].x();
    *y = img.points[k].y();
    *z = img.points[k].z();
    *in = img.intensities[k];
    const uint32_t packed = (static_cast<uint32_t>(img.rgb[k][0]) << 16) |
                            (static_cast<uint32_t>(img.rgb[k][1]) << 8) | img.rgb[k][2];
    float f;
    std::memcpy(&f, &packed, sizeof(f));
    *rgb = f;
    ++x, ++y, ++z, ++in, ++rgb;
  }
  return cloud;
}

std::vector<uint8_t> validityMask(const rosi::RangeImage& img) {
  std::vector<uint8_t> mask((img.size() + 7) / 8, 0);
  for (size_t k = 0; k < img.size(); ++k)
    if (img.valid[k]) mask[k / 8] |= static_cast<uint8_t>(1u << (k % 8));
  return mask;
}

bool cameraModelFromInfo(const sensor_msgs::CameraInfo& info,
                         const Eigen::Isometry3d& camera_from_rosi, rosi::CameraModel* camera,
                         std::string* error) {
  rosi::CameraModel c;
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K(r, k) = info.K[3 * r + k];
  if (!info.D.empty()) {
    if (info.distortion_model != "plumb_bob" && info.distortion_model != "rational_polynomial") {
      if (error) *error = "unsupported camera distortion model '" + info.distortion_model + "'";
      return false;
    }
    bool any = false;
    for (double d : info.D) any |= d != 0.0;
    if (any) c.D.assign(info.D.begin(), info.D.begin() + std::min<size_t>(5, info.D.size()));
  }
  c.camera_from_rosi = camera_from_rosi;
  if (!c.valid(error)) return false;
  *camera = c;
  return true;
}

visualization_msgs::Marker toMeshMarker(const rosi::RangeImage& img, const rosi::Mesh& mesh,
                                        const std::string& frame, const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = "rosi_mesh";
  m.id = 0;
  m.type = visualization_msgs::Marker::TRIANGLE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = m.color.g = m.color.b = 1.0f;
  m.color.a = 1.0f;
  std::vector<Eigen::Vector3f> v, c;
  rosi::triangleListData(img, mesh, &v, &c);
  m.points.resize(v.size());
  m.colors.resize(c.size());
  for (size_t k = 0; k < v.size(); ++k) {
    m.points[k].x = v[k].x();
    m.points[k].y = v[k].y();
    m.points[k].z = v[k].z();
    m.colors[k].r = c[k].x();
    m.colors[k].g = c[k].y();
    m.colors[k].b = c[k].z();
    m.colors[k].a = 1.0f;
  }
  return m;
}

coop_mapping::LandmarkObservation toObservation(const rosi::GeometricFeature& f,
                                                const Eigen::Isometry3d& base_from_rosi,
                                                double range_sigma) {
  coop_mapping::LandmarkObservation o;
  o.landmark_id = 0;
  o.landmark_class = f.landmark_class;
  o.point.x = f.centre.x();
  o.point.y = f.centre.y();
  o.point.z = f.centre.z();
  const Eigen::Vector3d b = base_from_rosi * f.centre;
  o.point_base.x = b.x();
  o.point_base.y = b.y();
  o.point_base.z = b.z();
  // Isotropic: range noise plus the extent quantisation (sample spacing grows with distance).
  const double s = std::hypot(range_sigma, 0.01 + 0.005 * f.distance);
  for (int k = 0; k < 9; ++k) o.covariance[k] = 0.0;
  o.covariance[0] = o.covariance[4] = o.covariance[8] = s * s;
  o.range = b.norm();
  o.bearing = std::atan2(b.y(), b.x());
  o.elevation = o.range > 0.0 ? std::asin(b.z() / o.range) : 0.0;
  o.visibility = 1.0 / (1.0 + f.distance);
  o.width = f.width;
  o.height = f.height;
  o.bbox_x = f.bbox.x;
  o.bbox_y = f.bbox.y;
  o.bbox_width = f.bbox.width;
  o.bbox_height = f.bbox.height;
  const int xs[4] = {f.bbox.x, f.bbox.x + f.bbox.width, f.bbox.x + f.bbox.width, f.bbox.x};
  const int ys[4] = {f.bbox.y, f.bbox.y, f.bbox.y + f.bbox.height, f.bbox.y + f.bbox.height};
  for (int k = 0; k < 4; ++k) {
    geometry_msgs::Point p;
    p.x = xs[k];
    p.y = ys[k];
    p.z = 0.0;  // no disparity for the RoSi camera
    o.corners.push_back(p);
  }
  return o;
}

}  // namespace coop_mapping
