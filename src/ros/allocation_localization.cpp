// slave_agent's localization glue (see allocation_localization.h).
#include "coop_mapping/ros/allocation_localization.h"

#include <tf2/utils.h>
#include <tf2_ros/buffer.h>

#include <cmath>

#include "coop_mapping/ros/allocation_conversions.h"
#include "coop_mapping/ros/coordinator_conversions.h"

namespace coop_mapping {

SlaveLocalization::SlaveLocalization(ros::NodeHandle nh, const Params& p, tf2_ros::Buffer* tf)
    : p_(p), tf_(tf) {
  map_pub_ = nh.advertise<FeatureMap>(p_.map_out_topic, 1, true);
  initial_sub_ = nh.subscribe("initialpose", 2, &SlaveLocalization::onInitialPose, this);
  odom_sub_ = nh.subscribe("odom", 20, &SlaveLocalization::onOdom, this);
  if (!p_.frame_pose_topic.empty())
    frame_sub_ = nh.subscribe(p_.frame_pose_topic, 10, &SlaveLocalization::onFramePose, this);
}

void SlaveLocalization::onFeatureMap(const std::string& source, const FeatureMap& map) {
  if (const auto err = checkMessage(map)) {
    ROS_WARN("slave_agent %s: feature map from %s rejected: %s", p_.self.c_str(), source.c_str(),
             err->c_str());
    return;
  }
  if (!map.header.frame_id.empty() && map.header.frame_id != p_.map_frame) {
    ROS_WARN("slave_agent %s: feature map from %s in frame '%s' rejected (expected '%s')",
             p_.self.c_str(), source.c_str(), map.header.frame_id.c_str(), p_.map_frame.c_str());
    return;
  }
  if (map.landmarks.empty())
    ROS_WARN(
        "slave_agent %s: feature map from %s has no landmarks: the EKF localizes by "
        "odometry only",
        p_.self.c_str(), source.c_str());
  else
    ROS_INFO("slave_agent %s: feature map with %zu landmarks from %s -> %s (EKF localization)",
             p_.self.c_str(), map.landmarks.size(), source.c_str(), map_pub_.getTopic().c_str());
  landmarks_.clear();
  for (const auto& l : map.landmarks)
    if (l.landmark_class == 1 || l.landmark_class == 2)  // LandmarkObservation DOOR / EXTINGUISHER
      landmarks_.push_back({l.position.x, l.position.y});
  FeatureMap out = map;
  if (out.header.frame_id.empty()) out.header.frame_id = p_.map_frame;
  map_pub_.publish(out);
}

void SlaveLocalization::onInitialPose(
    const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  std::string err;
  if (!planarPose(msg->pose.pose, &err) ||
      (!msg->header.frame_id.empty() && msg->header.frame_id != p_.map_frame)) {
    ROS_WARN("slave_agent %s: initial pose rejected: %s", p_.self.c_str(),
             err.empty() ? ("frame '" + msg->header.frame_id + "'").c_str() : err.c_str());
    return;
  }
  initial_ = msg->pose.pose;
}

bool SlaveLocalization::initialPose(double* x, double* y, double* theta) const {
  if (!initial_) return false;
  const auto p = planarPose(*initial_);
  if (!p) return false;
  *x = (*p)[0];
  *y = (*p)[1];
  *theta = (*p)[2];
  return true;
}

void SlaveLocalization::onFramePose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  std::string err;
  if (!planarPose(msg->pose.pose, &err)) {
    ROS_WARN_THROTTLE(5.0, "slave_agent %s: EKF frame pose rejected: %s", p_.self.c_str(),
                      err.c_str());
    return;
  }
  frame_poses_[msg->header.stamp] = msg->pose.pose;
  while (frame_poses_.size() > 16) frame_poses_.erase(frame_poses_.begin());
}

bool SlaveLocalization::ekfRunning() const {
  return !p_.frame_pose_topic.empty() && frame_sub_.getNumPublishers() > 0;
}

SlaveLocalization::ScanPose SlaveLocalization::scanPose(const ScanResult& scan,
                                                        const ros::Time& waiting_since,
                                                        const ros::Time& now,
                                                        geometry_msgs::Pose* pose) {
  if (!ekfRunning()) return ScanPose::kUnchanged;
  const auto it = frame_poses_.find(scan.header.stamp);
  if (it == frame_poses_.end()) {
    if ((now - waiting_since).toSec() < p_.scan_pose_wait) return ScanPose::kWait;
    ROS_WARN(
        "slave_agent %s: no EKF pose for the scan of task %u (stamp %.3f) after %.1f s; "
        "sending the pose from tf at the scan start",
        p_.self.c_str(), scan.task_id, scan.header.stamp.toSec(), p_.scan_pose_wait);
    return ScanPose::kUnchanged;
  }
  const std::string sensor = scan.cloud.header.frame_id;
  geometry_msgs::TransformStamped mount;
  try {
    mount = tf_->lookupTransform(p_.base_frame, sensor, ros::Time(0));
  } catch (const std::exception& e) {
    ROS_WARN("slave_agent %s: no mount %s -> %s (%s); scan pose of task %u from tf",
             p_.self.c_str(), p_.base_frame.c_str(), sensor.c_str(), e.what(), scan.task_id);
    return ScanPose::kUnchanged;
  }
  const auto base = planarPose(it->second);
  if (!base) return ScanPose::kUnchanged;
  *pose = sensorPoseInMap(*base, mount.transform);
  return ScanPose::kEkf;
}

void SlaveLocalization::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& q = msg->pose.pose.orientation;
  if (!std::isfinite(msg->pose.pose.position.x) || !std::isfinite(msg->pose.pose.position.y) ||
      !std::isfinite(q.x + q.y + q.z + q.w)) {
    ROS_WARN_THROTTLE(5.0, "slave_agent %s: odometry with a non-finite pose ignored",
                      p_.self.c_str());
    return;
  }
  odom_ = *msg;
}

std::optional<exploration::Pose2D> SlaveLocalization::pose() {
  exploration::Pose2D pose;
  std::string source;
  try {
    const auto t = tf_->lookupTransform(p_.map_frame, p_.base_frame, ros::Time(0));
    pose = {t.transform.translation.x, t.transform.translation.y,
            tf2::getYaw(t.transform.rotation)};
    source = "tf";
  } catch (const tf2::TransformException&) {
    if (!odom_) return std::nullopt;
    // The odom origin in the map: the known start pose (initialpose) or ~initial_pose.
    double ix = p_.initial_x, iy = p_.initial_y, ith = p_.initial_theta;
    const bool known = initialPose(&ix, &iy, &ith);
    const auto& o = odom_->pose.pose;
    const double c = std::cos(ith), s = std::sin(ith);
    pose = {ix + c * o.position.x - s * o.position.y, iy + s * o.position.x + c * o.position.y,
            exploration::normalizeAngle(ith + tf2::getYaw(o.orientation))};
    source = known ? "odom+initialpose" : "odom";
  }
  if (source != pose_source_) {
    if (source == "tf")
      ROS_INFO("slave_agent %s: localization from tf %s -> %s (EKF localization mode)",
               p_.self.c_str(), p_.map_frame.c_str(), p_.base_frame.c_str());
    else
      ROS_WARN(
          "slave_agent %s: no tf %s -> %s; localizing by odometry from %s -- no EKF "
          "correction",
          p_.self.c_str(), p_.map_frame.c_str(), p_.base_frame.c_str(),
          source == "odom" ? "~initial_pose" : "the initialpose");
    pose_source_ = source;
  }
  return pose;
}

void SlaveLocalization::holdScan(const ScanResult& scan, const ros::Time& now) {
  held_ = scan;
  held_since_ = now;
}

std::optional<ScanResult> SlaveLocalization::readyScan(const ros::Time& now) {
  if (!held_) return std::nullopt;
  geometry_msgs::Pose ekf_pose;
  const auto how = scanPose(*held_, held_since_, now, &ekf_pose);
  if (how == ScanPose::kWait) return std::nullopt;
  ScanResult out = std::move(*held_);
  held_.reset();
  if (how == ScanPose::kEkf) {
    ROS_INFO(
        "slave_agent %s: scan of task %u at (%.3f, %.3f) by the EKF (tf at the scan start: "
        "(%.3f, %.3f))",
        p_.self.c_str(), out.task_id, ekf_pose.position.x, ekf_pose.position.y,
        out.scan_pose.position.x, out.scan_pose.position.y);
    out.scan_pose = ekf_pose;
  }
  return out;
}

}  // namespace coop_mapping
