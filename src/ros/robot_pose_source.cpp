// A master's map pose from tf or odometry: see robot_pose_source.h.
#include "coop_mapping/ros/robot_pose_source.h"

#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;

RobotPoseSource::RobotPoseSource(const std::string& robot, const std::string& map_frame,
                                 const std::string& base_frame, bool use_tf,
                                 const ex::Pose2D& start_pose)
    : robot_(robot),
      map_frame_(map_frame),
      base_frame_(base_frame),
      use_tf_(use_tf),
      start_pose_(start_pose) {
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
}

RobotPoseSource::~RobotPoseSource() = default;

void RobotPoseSource::setOdom(const ex::Pose2D& odom_pose) {
  odom_pose_ = odom_pose;
  have_odom_ = true;
}

std::optional<ex::Pose2D> RobotPoseSource::pose() const {
  if (use_tf_) {
    try {
      const auto t = tf_buffer_->lookupTransform(map_frame_, base_frame_, ros::Time(0));
      const ex::Pose2D p{t.transform.translation.x, t.transform.translation.y,
                         tf2::getYaw(t.transform.rotation)};
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta))
        return std::nullopt;
      return p;
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: no %s -> %s yet (%s)", robot_.c_str(),
                        map_frame_.c_str(), base_frame_.c_str(), e.what());
      return std::nullopt;
    }
  }
  if (!have_odom_) return std::nullopt;
  const double c = std::cos(start_pose_.theta), s = std::sin(start_pose_.theta);
  return ex::Pose2D{start_pose_.x + c * odom_pose_.x - s * odom_pose_.y,
                    start_pose_.y + s * odom_pose_.x + c * odom_pose_.y,
                    ex::normalizeAngle(start_pose_.theta + odom_pose_.theta)};
}

bool RobotPoseSource::canTransform(const std::string& frame, const ros::Time& stamp) const {
  return !use_tf_ || tf_buffer_->canTransform(map_frame_, frame, stamp);
}

bool RobotPoseSource::laserPose(const ros::Time& stamp, const std::string& frame,
                                ex::Pose2D* pose) const {
  geometry_msgs::TransformStamped t;
  try {
    if (use_tf_) {
      try {
        t = tf_buffer_->lookupTransform(map_frame_, frame, stamp);
      } catch (const tf2::TransformException&) {
        t = tf_buffer_->lookupTransform(map_frame_, frame, ros::Time(0));
      }
      *pose = ex::Pose2D{t.transform.translation.x, t.transform.translation.y,
                         tf2::getYaw(t.transform.rotation)};
      return true;
    }
    t = tf_buffer_->lookupTransform(base_frame_, frame, ros::Time(0));  // static mount
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "master_explorer %s: no transform for the scan frame %s (%s)",
                      robot_.c_str(), frame.c_str(), e.what());
    return false;
  }
  const auto base = this->pose();
  if (!base) return false;
  const double c = std::cos(base->theta), s = std::sin(base->theta);
  const double mx = t.transform.translation.x, my = t.transform.translation.y;
  *pose = ex::Pose2D{base->x + c * mx - s * my, base->y + s * mx + c * my,
                     ex::normalizeAngle(base->theta + tf2::getYaw(t.transform.rotation))};
  return true;
}

}  // namespace exploration_ros
}  // namespace coop_mapping
