// Localization glue of slave_agent (thesis 3.5.2, 4.3.3): "the packet also contains the maps
// needed by the slaves in order to localize themselves". The slave's ekf_slam runs in
// localization-only mode (known map, no augmentation) on the slave's odometry and the RoSi
// features of every scan (rosi/features). This class
//  - forwards the master's feature-based map (map ID 2) to ekf_slam on `master_feature_map`
//    (latched; ekf_slam ~map_topic), refusing maps with non-finite landmarks;
//  - gives the robot's pose: map -> base_link from tf (ekf_slam in localization mode publishes
//    map -> <ns>/odom), else the known start pose (`initialpose`, PoseWithCovarianceStamped in
//    the map frame) or ~initial_pose composed with the odometry (`odom`);
//  - gives the scanning pose of a RoSi result corrected by that scan's own features: ekf_slam
//    publishes `slam/frame_pose` stamped with each fused landmark frame; the RoSi features and
//    the ScanResult carry the same stamp (the scan start), so the scan pose is that pose
//    composed with the base -> rosi mount (the slave stands still while it scans); a result
//    is held until that pose is in (holdScan / readyScan).
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/exploration/types.h"

namespace tf2_ros {
class Buffer;
}

namespace coop_mapping {

class SlaveLocalization {
 public:
  struct Params {
    std::string self;        ///< robot name (log lines)
    std::string map_frame;   ///< "map"
    std::string base_frame;  ///< "<ns>/base_link"
    std::string map_out_topic = "master_feature_map";
    std::string frame_pose_topic = "slam/frame_pose";  ///< empty: keep rosi_capture's pose
    double scan_pose_wait = 3.0;  ///< s (sim) to wait for the EKF pose of a scan
    double initial_x = 0.0, initial_y = 0.0, initial_theta = 0.0;  ///< ~initial_pose
  };
  enum class ScanPose { kEkf, kWait, kUnchanged };

  /// @brief Subscribes initialpose, odom and ~frame_pose_topic, advertises ~map_out_topic
  /// (relative).
  SlaveLocalization(ros::NodeHandle nh, const Params& p, tf2_ros::Buffer* tf);

  /// @brief The master's FB map: validated and forwarded to ekf_slam. An empty map (a master
  /// without perception) is forwarded too, with one WARN line: odometry only.
  void onFeatureMap(const std::string& source, const FeatureMap& map);

  /// @brief The known start pose (map frame) from `initialpose`, if one arrived.
  bool initialPose(double* x, double* y, double* theta) const;

  /// @brief map -> base_link from tf, else the start pose (+) odometry; nullopt without
  /// either. Logs when the source changes. May be non-finite (a bad transform).
  std::optional<exploration::Pose2D> pose();

  /// @brief Holds a RoSi result until its scanning pose is known (replaces a held one).
  void holdScan(const ScanResult& scan, const ros::Time& now);
  bool holdingScan() const { return held_.has_value(); }
  void dropScan() { held_.reset(); }
  /// @brief The held result with its scanning pose (scanPose) once known or waited for long
  /// enough; nullopt while waiting (or nothing held).
  std::optional<ScanResult> readyScan(const ros::Time& now);

  /// @brief Scanning pose of `scan` (rosi frame in map) from the EKF pose at the scan's
  /// stamp: kEkf (*pose set), kWait (not fused yet, waited less than scan_pose_wait since
  /// `waiting_since`) or kUnchanged (no EKF running, or it did not answer: keep the pose
  /// rosi_capture took from tf, one WARN line).
  ScanPose scanPose(const ScanResult& scan, const ros::Time& waiting_since, const ros::Time& now,
                    geometry_msgs::Pose* pose);

  /// @brief True while an ekf_slam publishes slam/frame_pose.
  bool ekfRunning() const;

  /// @brief Floor positions of the doors and extinguishers of the last accepted map (what the
  /// RoSi feature extraction finds, Alg. 6.4).
  const std::vector<allocation::Point2>& landmarks() const { return landmarks_; }

 private:
  void onFramePose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);

  Params p_;
  tf2_ros::Buffer* tf_;
  ros::Publisher map_pub_;
  ros::Subscriber frame_sub_, initial_sub_, odom_sub_;
  std::optional<nav_msgs::Odometry> odom_;
  std::string pose_source_;  ///< "tf", "odom" or "odom+initialpose" (logged when it changes)
  std::optional<ScanResult> held_;
  ros::Time held_since_;
  std::map<ros::Time, geometry_msgs::Pose> frame_poses_;  ///< base in map, by frame stamp
  std::optional<geometry_msgs::Pose> initial_;
  std::vector<allocation::Point2> landmarks_;
};

}  // namespace coop_mapping
