// The stereo_features node (thesis 6.4, 5.3.1): synchronised left/right images of a master's
// stereo pair in, classified landmarks (doors, extinguishers, door corners), a debug image
// and visual robot detections out. A thin wrapper over coop_features.
//
// Subscribes (relative): stereo/left/image_raw, stereo/right/image_raw (synchronised),
//   stereo/left/camera_info, stereo/right/camera_info (latest kept).
// Publishes: landmarks (LandmarkObservationArray), robot_detections (RobotPoseDetection),
//   ~debug_image (sensor_msgs/Image, bgr8, only when subscribed).
// Frames: the camera frame is the left image's frame_id; ~base_frame (default
//   "<ns>/base_link") through tf2, falling back to the URDF in ~urdf_file.
#pragma once

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

#include "coop_mapping/features/extractor.h"
#include "coop_mapping/features/robot_detector.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace coop_mapping {

/// @brief Reads the features parameters (defaults = FeatureConfig::defaults(), the values of
/// config/stereo_features.yaml); false with a reason on a bad value.
bool readFeatureParams(const ros::NodeHandle& pnh, features::FeatureConfig* cfg,
                       features::RobotDetectorConfig* robot, std::string* error);

class StereoFeaturesNode {
 public:
  StereoFeaturesNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~StereoFeaturesNode();
  bool ok() const { return ok_; }

 private:
  using Policy =
      message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image>;
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right);
  void onInfo(const sensor_msgs::CameraInfoConstPtr& msg, bool left);
  bool cameraMount(const std::string& camera_frame, const ros::Time& stamp, Eigen::Isometry3d* out);

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  features::FeatureConfig cfg_;
  features::RobotDetectorConfig robot_cfg_;
  std::unique_ptr<features::StereoFeatureExtractor> extractor_;
  std::string base_frame_, urdf_file_, robot_label_;
  bool detect_robots_ = true;
  message_filters::Subscriber<sensor_msgs::Image> left_sub_, right_sub_;
  std::unique_ptr<message_filters::Synchronizer<Policy>> sync_;
  ros::Subscriber left_info_sub_, right_info_sub_;
  sensor_msgs::CameraInfoConstPtr left_info_, right_info_;
  ros::Publisher landmarks_pub_, robots_pub_, debug_pub_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::optional<Eigen::Isometry3d> mount_;  ///< base_T_camera once known (a static mount)
  std::string mount_frame_;
  uint64_t frames_ = 0, skipped_ = 0;
};

}  // namespace coop_mapping
