// rosi_capture: the RoSi range capture node of a slave (thesis 6.5, 5.3.2). Thin ROS wrapper
// over coop_rosi: a scan request starts rosi_sim's scanner, the lines of that scan are
// collected, assembled (6.5.1), textured (6.5.3), triangulated, searched for geometric
// features (Alg. 6.3/6.4) and for a master's beacons (5.3.2), and published.
//
// Interface (relative names, in the slave's namespace):
//   service rosi/scan (coop_mapping/StartScan)  starts a scan; replies at once (accepted,
//                                               scan_id), results follow on the topics
//   calls   rosi/start (coop_mapping/StartScan) the scanner driver (rosi_sim)
//   sub     rosi/lines (coop_mapping/RosiLine), rosi/camera/image_raw, rosi/camera/camera_info
//   pub     rosi/points (PointCloud2 x,y,z,intensity,rgb in <ns>/rosi), rosi/mesh (Marker),
//           rosi/features (LandmarkObservationArray), rosi/master_pose (RobotPoseDetection),
//           rosi/scan_done (ScanResult), rosi/scan_status (RosiScanStatus; also partial scans)
//
// Replay mode (~replay: true, for a bag written by record.launch): no scanner to start; a scan
// begins with the first line of a new scan_id and ends with the driver's rosi/scan_finished
// (std_msgs/UInt32) that the bag holds, so recorded raw lines go through the same assembly,
// texture and feature extraction as live (the task id is then the scan id).
#pragma once

#include <coop_mapping/RosiLine.h>
#include <coop_mapping/StartScan.h>
#include <geometry_msgs/Pose.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/UInt32.h>

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/rosi/geometric_features.h"
#include "coop_mapping/rosi/laser_detector.h"
#include "coop_mapping/rosi/range_image.h"
#include "coop_mapping/rosi/texture.h"
#include "coop_mapping/rosi/triangulation.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace coop_mapping {

class RosiCapture {
 public:
  RosiCapture(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~RosiCapture();
  /// @brief False when the parameters were unusable (the node then shuts down).
  bool ok() const { return ok_; }

 private:
  struct ActiveScan {
    bool active = false;
    uint32_t task_id = 0;
    uint32_t scan_id = 0;
    ros::Time start;
    ros::Time deadline;      // start + duration + margin
    ros::Time last_line;     // arrival of the latest line
    ros::Time finish_after;  // replay mode: scan_finished came before all lines; finish then
    uint32_t expected_lines = 0;
    uint32_t rejected = 0;
    std::map<uint32_t, rosi::LineData> lines;  // by line_index
    bool have_pose = false;
    geometry_msgs::Pose scan_pose;
  };

  bool readParameters(ros::NodeHandle& pnh);
  bool readFeatureClasses(ros::NodeHandle& pnh);
  bool readMounts(ros::NodeHandle& pnh);
  bool onScan(coop_mapping::StartScan::Request& req, coop_mapping::StartScan::Response& res);
  void onLine(const coop_mapping::RosiLine::ConstPtr& msg);
  void onImage(const sensor_msgs::Image::ConstPtr& msg);
  void onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg);
  void onTimer(const ros::TimerEvent&);
  void onScanFinished(const std_msgs::UInt32::ConstPtr& msg);
  /// @brief Replay mode: starts collecting scan_id's lines (the latest tf pose, as live).
  void beginReplayedScan(uint32_t scan_id, const ros::Time& stamp);
  /// @brief Scanning pose: rosi frame in the map frame at @p stamp (zero = latest).
  void lookupScanPose(const ros::Time& stamp);
  void finishReplayedScan();
  void finish(bool timed_out);
  // Steps of finish().
  std::string partialScanReason() const;
  std::vector<rosi::GeometricFeature> textureAndFeatures(rosi::RangeImage* img,
                                                         std::string* texture_note);
  void detectMaster(const rosi::RangeImage& img, const ros::Time& stamp);
  void publishStatus(bool complete, uint32_t points, uint32_t features, const std::string& msg);

  ros::NodeHandle nh_;
  ros::ServiceServer scan_srv_;
  ros::ServiceClient start_client_;
  ros::Subscriber line_sub_, image_sub_, info_sub_, finished_sub_;
  ros::Publisher points_pub_, mesh_pub_, features_pub_, master_pub_, done_pub_, status_pub_;
  ros::Timer timer_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;

  // Parameters (read once).
  bool ok_ = true;
  std::string robot_, rosi_frame_, base_frame_, map_frame_, ply_dir_, detected_robot_;
  double scan_time_ = 6.0, line_rate_ = 20.0, timeout_margin_ = 2.0, range_sigma_ = 0.005;
  bool publish_mesh_ = true, detect_master_ = true, wait_for_camera_ = true, replay_ = false;
  rosi::GeometryConfig geometry_;
  rosi::TextureConfig texture_;
  rosi::TriangulationConfig triangulation_;
  rosi::FeatureConfig feature_config_;
  std::vector<rosi::FeatureClassSpec> classes_;
  rosi::BeaconLayout beacons_;
  rosi::BeaconDetectorConfig beacon_config_;
  Eigen::Isometry3d base_from_rosi_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_from_rosi_ = Eigen::Isometry3d::Identity();

  // State.
  ActiveScan scan_;
  uint32_t next_local_scan_id_ = 1;
  uint32_t last_replayed_scan_ = 0;  // replay mode: the latest scan_id begun
  cv::Mat image_;                    // latest bgr8 camera image
  ros::Time image_stamp_;
  bool have_info_ = false;
  sensor_msgs::CameraInfo info_;
};

}  // namespace coop_mapping
