#include "coop_mapping/ros/features_conversions.h"

#include <cmath>

namespace coop_mapping {
namespace features_ros {

bool cameraFromInfo(const sensor_msgs::CameraInfo& left, const sensor_msgs::CameraInfo& right,
                    features::StereoCamera* cam, std::string* error) {
  if (left.width != right.width || left.height != right.height) {
    if (error) *error = "left and right camera_info sizes differ";
    return false;
  }
  return features::StereoCamera::fromProjection(left.P.data(), right.P.data(),
                                                static_cast<int>(left.width),
                                                static_cast<int>(left.height), cam, error);
}

LandmarkObservation makeObservation(uint8_t cls, const Eigen::Vector3d& p_cam,
                                    const Eigen::Matrix3d& cov_cam,
                                    const Eigen::Isometry3d& base_T_cam) {
  LandmarkObservation o;
  o.landmark_id = 0;
  o.landmark_class = cls;
  o.point.x = p_cam.x();
  o.point.y = p_cam.y();
  o.point.z = p_cam.z();
  const Eigen::Vector3d pb = base_T_cam * p_cam;
  o.point_base.x = pb.x();
  o.point_base.y = pb.y();
  o.point_base.z = pb.z();
  const Eigen::Matrix3d R = base_T_cam.linear();
  const Eigen::Matrix3d cb = R * cov_cam * R.transpose();
  for (int i = 0; i < 9; ++i) o.covariance[i] = cb(i / 3, i % 3);
  const Eigen::Vector3d d = pb - base_T_cam.translation();
  o.range = d.norm();
  o.bearing = std::atan2(d.y(), d.x());
  o.elevation = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return o;
}

LandmarkObservationArray toMessage(const features::ExtractionResult& result,
                                   const Eigen::Isometry3d& base_T_cam,
                                   const std_msgs::Header& left_header) {
  LandmarkObservationArray out;
  out.header = left_header;
  for (const features::StereoFeature& f : result.features) {
    LandmarkObservation o =
        makeObservation(static_cast<uint8_t>(f.cls), f.point, f.covariance, base_T_cam);
    o.visibility = f.visibility;
    o.width = f.width;
    o.height = f.height;
    const cv::Rect& b = f.left.region.bbox;
    o.bbox_x = b.x;
    o.bbox_y = b.y;
    o.bbox_width = b.width;
    o.bbox_height = b.height;
    for (const features::Corner& c : f.corners) {
      geometry_msgs::Point p;
      p.x = c.left.x;
      p.y = c.left.y;
      p.z = c.disparity;
      o.corners.push_back(p);
    }
    out.observations.push_back(o);
    for (const features::Corner& c : f.corners) {
      LandmarkObservation k = makeObservation(LandmarkObservation::CLASS_DOOR_CORNER, c.point,
                                              c.covariance, base_T_cam);
      k.visibility = f.visibility;
      k.bbox_x = static_cast<int>(std::lround(c.left.x));
      k.bbox_y = static_cast<int>(std::lround(c.left.y));
      k.bbox_width = k.bbox_height = 1;
      geometry_msgs::Point p;
      p.x = c.left.x;
      p.y = c.left.y;
      p.z = c.disparity;
      k.corners.push_back(p);
      out.observations.push_back(k);
    }
  }
  return out;
}

RobotPoseDetection toMessage(const features::RobotDetection& d, const std::string& base_frame,
                             const ros::Time& stamp, const std::string& robot) {
  RobotPoseDetection m;
  m.header.frame_id = base_frame;
  m.header.stamp = stamp;
  m.robot = robot;
  m.pose.x = d.x;
  m.pose.y = d.y;
  m.pose.theta = d.theta;
  for (int i = 0; i < 9; ++i) m.covariance[i] = d.covariance(i / 3, i % 3);
  return m;
}

}  // namespace features_ros
}  // namespace coop_mapping
