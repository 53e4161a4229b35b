#include "coop_mapping/ros/slam_conversions.h"

#include <tf2/utils.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

namespace coop_mapping {
namespace slam_ros {

bool toObservation(const LandmarkObservation& msg, const Eigen::Vector3d& sensor_offset,
                   slam::Observation* out, std::string* reason) {
  if (!slam::isLandmarkClass(msg.landmark_class)) {
    if (reason) *reason = "unknown landmark class " + std::to_string(msg.landmark_class);
    return false;
  }
  const Eigen::Vector3d pb(msg.point_base.x, msg.point_base.y, msg.point_base.z);
  Eigen::Matrix3d C;
  for (int i = 0; i < 9; ++i) C(i / 3, i % 3) = msg.covariance[i];
  if (!pb.allFinite() || !C.allFinite()) {
    if (reason) *reason = "non-finite point_base or covariance";
    return false;
  }
  slam::Observation o;
  o.landmark_class = msg.landmark_class;
  o.landmark_id = msg.landmark_id;
  o.sensor_offset = sensor_offset;
  if (pb != Eigen::Vector3d::Zero()) {
    Eigen::Matrix3d R;
    o.z = slam::pointToMeasurement(pb, sensor_offset, 0.5 * (C + C.transpose()), &R);
    if (C != Eigen::Matrix3d::Zero()) o.R = R;
  } else {
    o.z = Eigen::Vector3d(msg.range, msg.bearing, msg.elevation);
    if (!o.z.allFinite()) {
      if (reason) *reason = "non-finite range/bearing/elevation";
      return false;
    }
  }
  if (!(o.z(0) > 0)) {
    if (reason) *reason = "non-positive range " + std::to_string(o.z(0));
    return false;
  }
  *out = o;
  return true;
}

LandmarkObservation toObservationMsg(const slam::Observation& o) {
  LandmarkObservation m;
  m.landmark_class = o.landmark_class;
  m.landmark_id = o.landmark_id;
  Eigen::Matrix3d Gz;
  const Eigen::Vector3d p =
      slam::inverseObserve(Eigen::Vector3d::Zero(), o.z, o.sensor_offset, nullptr, &Gz);
  const Eigen::Matrix3d C = Gz * o.R * Gz.transpose();
  m.point_base.x = p.x();
  m.point_base.y = p.y();
  m.point_base.z = p.z();
  for (int i = 0; i < 9; ++i) m.covariance[i] = C(i / 3, i % 3);
  m.range = o.z(0);
  m.bearing = o.z(1);
  m.elevation = o.z(2);
  return m;
}

FeatureMap toFeatureMap(const std::vector<slam::MapLandmark>& map, const std::string& frame,
                        const ros::Time& stamp) {
  FeatureMap m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.landmarks.reserve(map.size());
  for (const auto& l : map) {
    Landmark lm;
    lm.id = l.id;
    lm.landmark_class = l.landmark_class;
    lm.position.x = l.position.x();
    lm.position.y = l.position.y();
    lm.position.z = l.position.z();
    for (int i = 0; i < 9; ++i) lm.covariance[i] = l.covariance(i / 3, i % 3);
    lm.times_observed = l.times_observed;
    m.landmarks.push_back(lm);
  }
  return m;
}

std::vector<slam::MapLandmark> fromFeatureMap(const FeatureMap& msg, size_t* skipped) {
  std::vector<slam::MapLandmark> out;
  size_t bad = 0;
  for (const auto& lm : msg.landmarks) {
    slam::MapLandmark l;
    l.id = lm.id;
    l.landmark_class = lm.landmark_class;
    l.position = Eigen::Vector3d(lm.position.x, lm.position.y, lm.position.z);
    for (int i = 0; i < 9; ++i) l.covariance(i / 3, i % 3) = lm.covariance[i];
    l.times_observed = lm.times_observed;
    if (!l.position.allFinite() || !l.covariance.allFinite() ||
        !slam::isLandmarkClass(l.landmark_class)) {
      ++bad;
      continue;
    }
    out.push_back(l);
  }
  if (skipped) *skipped = bad;
  return out;
}

visualization_msgs::MarkerArray toMarkers(const std::vector<slam::MapLandmark>& map,
                                          const std::string& frame, const ros::Time& stamp,
                                          double n_sigma) {
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker clear;
  clear.header.frame_id = frame;
  clear.header.stamp = stamp;
  clear.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(clear);
  for (const auto& l : map) {
    visualization_msgs::Marker m;
    m.header = clear.header;
    m.ns = "landmarks";
    m.id = static_cast<int>(l.id);
    m.type = visualization_msgs::Marker::SPHERE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = l.position.x();
    m.pose.position.y = l.position.y();
    m.pose.position.z = l.position.z();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 *
                                                      (l.covariance + l.covariance.transpose()));
    Eigen::Matrix3d V = es.eigenvectors();
    if (V.determinant() < 0) V.col(2) = -V.col(2);  // a proper rotation
    const Eigen::Quaterniond q(V);
    m.pose.orientation.x = q.x();
    m.pose.orientation.y = q.y();
    m.pose.orientation.z = q.z();
    m.pose.orientation.w = q.w();
    const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
    // Diameter = 2 n sigma, at least 1 cm so that well-known landmarks remain visible.
    m.scale.x = std::max(0.01, 2 * n_sigma * std::sqrt(ev(0)));
    m.scale.y = std::max(0.01, 2 * n_sigma * std::sqrt(ev(1)));
    m.scale.z = std::max(0.01, 2 * n_sigma * std::sqrt(ev(2)));
    // Colour per class: door blue, extinguisher red, corner cyan, point grey.
    m.color.a = 0.6f;
    switch (l.landmark_class) {
      case slam::kClassDoor:
        m.color.b = 1.0f;
        break;
      case slam::kClassExtinguisher:
        m.color.r = 1.0f;
        break;
      case slam::kClassDoorCorner:
        m.color.g = 0.8f;
        m.color.b = 0.8f;
        break;
      default:
        m.color.r = m.color.g = m.color.b = 0.7f;
        break;
    }
    arr.markers.push_back(m);
    visualization_msgs::Marker t = m;
    t.ns = "landmark_ids";
    t.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    t.text = std::to_string(l.id);
    t.pose.orientation = geometry_msgs::Quaternion();
    t.pose.orientation.w = 1.0;
    t.pose.position.z += 0.15;
    t.scale.x = t.scale.y = t.scale.z = 0.12;
    t.color.r = t.color.g = t.color.b = t.color.a = 1.0f;
    arr.markers.push_back(t);
  }
  return arr;
}

geometry_msgs::PoseWithCovariance toPoseWithCovariance(const Eigen::Vector3d& pose,
                                                       const Eigen::Matrix3d& cov) {
  geometry_msgs::PoseWithCovariance p;
  p.pose.position.x = pose(0);
  p.pose.position.y = pose(1);
  p.pose.orientation.z = std::sin(0.5 * pose(2));
  p.pose.orientation.w = std::cos(0.5 * pose(2));
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6x6 (x, y, z, roll, pitch, yaw)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.covariance[idx[r] * 6 + idx[c]] = cov(r, c);
  return p;
}

bool fromPoseWithCovariance(const geometry_msgs::PoseWithCovariance& msg, Eigen::Vector3d* pose,
                            Eigen::Matrix3d* cov, std::string* reason) {
  const auto& q = msg.pose.orientation;
  const double qn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  const Eigen::Vector3d p(msg.pose.position.x, msg.pose.position.y, tf2::getYaw(q));
  if (!p.allFinite() || !std::isfinite(qn)) {
    if (reason) *reason = "non-finite pose";
    return false;
  }
  if (!(qn > 0.5 && qn < 1.5)) {
    if (reason) *reason = "quaternion of norm " + std::to_string(qn) + " (not a rotation)";
    return false;
  }
  Eigen::Matrix3d C;
  const int idx[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C(r, c) = msg.covariance[idx[r] * 6 + idx[c]];
  if (!C.allFinite()) {
    if (reason) *reason = "non-finite covariance";
    return false;
  }
  C = 0.5 * (C + C.transpose());
  if (C(0, 0) < 0 || C(1, 1) < 0 || C(2, 2) < 0) {
    if (reason) *reason = "negative variance in the covariance";
    return false;
  }
  *pose = p;
  *cov = C;
  return true;
}

}  // namespace slam_ros
}  // namespace coop_mapping
