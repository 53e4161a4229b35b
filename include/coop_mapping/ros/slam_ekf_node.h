// ROS wrapper of the EKF-SLAM filter (node `ekf_slam`, one per robot namespace). Owns a
// slam::EkfSlam; reads its parameters once (~, defaults in config/ekf_slam.yaml).
//
// Subscribes: odom (nav_msgs/Odometry), landmarks (coop_mapping/LandmarkObservationArray),
//             in localization mode optionally ~map_topic (coop_mapping/FeatureMap);
//             optionally ~initial_pose_topic (PoseWithCovarianceStamped in the map frame, the
//             amcl / rviz `initialpose` convention): re-initialises the pose estimate.
// Publishes:  tf map -> <ns>/odom, slam/pose (PoseWithCovarianceStamped, map frame),
//             slam/frame_pose (PoseWithCovarianceStamped stamped with each fused landmark
//             frame's stamp: the corrected pose at that frame, e.g. a slave's scanning pose),
//             feature_map (coop_mapping/FeatureMap, latched), feature_map_markers (MarkerArray).
// Services:   save_map, load_map (coop_mapping/SaveMap; YAML files, slam/map_io.h).
//
// Timing: odometry is applied to the filter with a lag of ~obs_max_delay so that a landmark
// frame stamped t (stereo processing takes time) is fused at the odometry pose interpolated
// at t; tf and slam/pose are extrapolated to the newest odometry.
#pragma once

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <deque>
#include <map>
#include <memory>
#include <string>

#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/LandmarkObservationArray.h"
#include "coop_mapping/SaveMap.h"
#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/slam/ekf_slam.h"

namespace tf2_ros {
class TransformBroadcaster;
}

namespace coop_mapping {

class EkfSlamNode {
 public:
  EkfSlamNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~EkfSlamNode();
  /// @brief False when a required parameter or file was bad (logged; the node should exit).
  bool ok() const { return ok_; }

 private:
  struct OdomSample {
    ros::Time t;
    Eigen::Vector3d pose;     ///< (x, y, yaw) in the odom frame
    double v = 0.0, w = 0.0;  ///< the driver's speeds (twist) of the step ending at t
  };
  bool readParameters();
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onLandmarks(const LandmarkObservationArray::ConstPtr& msg);
  void onFeatureMap(const FeatureMap::ConstPtr& msg);
  void onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  bool onSaveMap(SaveMap::Request& req, SaveMap::Response& res);
  bool onLoadMap(SaveMap::Request& req, SaveMap::Response& res);
  void onMapTimer(const ros::TimerEvent&);
  /// Applies buffered odometry up to time t (interpolating the last step).
  void applyOdometryUntil(const ros::Time& t);
  void predictTo(const OdomSample& s);
  void processFrame(const LandmarkObservationArray& msg);
  void processPendingFrames();
  bool sensorOffset(const std::string& frame_id, Eigen::Vector3d* offset);
  void publishPose(const ros::Time& stamp);
  void publishMap(const ros::Time& stamp);
  void reportHealth();
  bool loadMapFile(const std::string& path, std::string* message);

  /// The node's name for log lines: its private namespace (as a nodelet, ros::this_node is
  /// the manager).
  std::string nodeName() const { return pnh_.getNamespace(); }
  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  slam::EkfSlam ekf_;
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  ros::Subscriber odom_sub_, landmarks_sub_, map_sub_, initial_sub_;
  ros::Publisher pose_pub_, frame_pose_pub_, map_pub_, marker_pub_;
  ros::ServiceServer save_srv_, load_srv_;
  ros::Timer map_timer_;

  // Parameters
  std::string robot_, map_frame_, odom_frame_, base_frame_, default_sensor_frame_;
  std::string output_dir_;
  double obs_max_delay_ = 0.3;
  double map_publish_rate_ = 1.0;
  bool publish_tf_ = true;

  // Filter timing
  bool have_odom_ = false;
  ros::Time last_tf_stamp_;  ///< stamp of the last map -> odom sent
  ros::Time filter_t_;
  Eigen::Vector3d filter_odom_ = Eigen::Vector3d::Zero();  ///< odom pose at filter_t_
  std::deque<OdomSample> odom_buf_;                        ///< received, not yet applied
  OdomSample latest_odom_;
  std::deque<LandmarkObservationArray> pending_frames_;  ///< newer than the newest odom
  std::map<std::string, Eigen::Vector3d> sensor_offsets_;
  slam::FilterHealth reported_health_;
  bool map_dirty_ = true;
  uint64_t frames_ = 0, rejected_ = 0;
};

}  // namespace coop_mapping
