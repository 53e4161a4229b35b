// Offline EKF-SLAM over a rosbag of odometry + landmark observations (CLI `ekf_offline`):
// as fast as the CPU allows, exact timing (each landmark frame is fused at the odometry pose
// interpolated at its stamp). Writes the final feature map (YAML), the trajectory (CSV) and,
// with ground truth in the bag (ground_truth/pose, map frame), the pose and landmark errors.
#pragma once

#include <string>

#include "coop_mapping/slam/ekf_slam.h"
#include "coop_mapping/slam/loop_simulation.h"

namespace coop_mapping {
namespace slam_ros {

struct OfflineOptions {
  std::string bag;
  std::string odom_topic;          ///< empty: the first topic ending in "odom"
  std::string landmarks_topic;     ///< empty: the first topic ending in "landmarks"
  std::string ground_truth_topic;  ///< empty: the first topic ending in "ground_truth/pose"
  std::string out_dir = ".";       ///< feature_map.yaml, trajectory.csv, errors.json
  std::string urdf;                ///< sensor mounts (stereo_left_optical etc.)
  std::string truth_map;           ///< optional feature map YAML of the true landmarks
  std::string map_frame = "map";
  bool has_start = false;  ///< else: first ground-truth pose, else the origin
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_sigma = Eigen::Vector3d::Zero();
  slam::EkfConfig config;
  /// Optional CSV, one row per observation: its stamp, class, outcome, landmark, d^2 and the
  /// point put into the map with the filter's and with the true pose (association analysis).
  std::string association_log;
  /// Process noise over the time the wheels turned (slam::motionDuration with the odometry's
  /// twist); false: over the stamps' difference (before session 4's fix).
  bool motion_dt = true;
  /// Pose of a landmark frame: the last odometry sample at or before its stamp (a driver whose
  /// sensors see the state of its last integration step) instead of linear interpolation.
  bool hold_odometry = false;
};

struct OfflineResult {
  size_t odom_messages = 0, frames = 0, observations = 0, rejected = 0;
  size_t landmarks = 0;
  bool has_ground_truth = false;
  double final_pose_error = -1;  ///< m (xy), vs ground truth
  double final_yaw_error = -1;   ///< rad
  double pose_rmse = -1;         ///< m (xy) over all odometry steps
  double landmark_rmse = -1;     ///< m: vs truth_map, else vs the ground-truth-pose map
  size_t landmarks_compared = 0;
  double cpu_seconds = 0;
  std::string map_file, trajectory_file, errors_file;
};

/// @brief Loads EkfConfig fields from a config/ekf_slam.yaml-style file (missing keys keep
/// their defaults). False with *error naming the file and key.
bool loadEkfConfig(const std::string& yaml, slam::EkfConfig* config, std::string* error);

/// @brief Runs the filter over the bag and writes the outputs. False with *error.
bool runOffline(const OfflineOptions& options, OfflineResult* result, std::string* error);

/// @brief Writes a bag of a seeded simulated loop: <robot>/odom, <robot>/landmarks (frame
/// <robot>/stereo_left_optical), <robot>/ground_truth/pose (map frame = world shifted to the
/// start pose), and next to it <bag>.truth_map.yaml with the true landmarks (map frame).
bool simulateBag(const std::string& bag, const slam::LoopSimConfig& config,
                 const std::vector<slam::MapLandmark>& landmarks, const std::string& floor_plan,
                 const std::string& robot, std::string* error);

}  // namespace slam_ros
}  // namespace coop_mapping
