// rosi_sim: the simulated RoSi II of one slave (thesis 6.5.1, issue 3). Publishes raw line
// scans (coop_mapping/RosiLine on rosi/lines) while a scan runs, the rotation as tf
// <ns>/rosi -> <ns>/rosi_scanner, and the RoSi camera image (rosi/camera/*). A scan starts
// on request (service rosi/start) and finishes after the simulated scan time; a request
// during a scan is refused as busy. The robot's pose comes from its own ground_truth/pose.
#pragma once

#include <coop_mapping/StartScan.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <memory>
#include <string>

#include "coop_mapping/ros/sim_common.h"
#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/rosi_scanner.h"

namespace tf2_ros {
class TransformBroadcaster;
}

namespace coop_mapping {
namespace sim_ros {

class RosiSim {
 public:
  RosiSim(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~RosiSim();
  bool ok() const { return ok_; }

 private:
  bool readParameters();
  void onPose(const geometry_msgs::PoseStamped::ConstPtr& msg);
  bool onStart(coop_mapping::StartScan::Request& req, coop_mapping::StartScan::Response& res);
  void onLine(const ros::TimerEvent& e);
  void onIdle(const ros::TimerEvent& e);
  void publishJoint(const ros::Time& stamp, double beta);
  void publishCamera(const ros::Time& stamp);
  Eigen::Isometry3d worldTRosi() const;

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  std::string robot_, rosi_frame_, scanner_frame_, camera_frame_;
  std::shared_ptr<sim::World> world_;
  MapAnchor anchor_;
  OtherRobots others_;
  sim::RosiConfig cfg_;
  std::unique_ptr<sim::RosiScanner> scanner_;
  std::unique_ptr<sim::Renderer> renderer_;
  sim::CameraIntrinsics cam_K_;
  sensor_msgs::CameraInfo cam_info_;
  sim::RenderOutput cam_img_;
  Eigen::Isometry3d rosi_mount_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_mount_ = Eigen::Isometry3d::Identity();

  bool have_pose_ = false;
  sim::Pose2 pose_;  ///< robot base pose (world)
  bool scanning_ = false;
  uint32_t scan_id_ = 0;
  uint32_t task_id_ = 0;
  int line_ = 0, lines_total_ = 0;
  double speed_ = 0.0;  ///< rotation speed of the running scan
  double beta0_ = 0.0, beta_ = 0.0;
  ros::Time scan_start_;
  ros::Time last_joint_stamp_;  ///< newest rotation tf sent (tf2 refuses a repeated stamp)
  bool publish_joint_ = true;

  ros::Subscriber pose_sub_;
  ros::Publisher lines_pub_, image_pub_, info_pub_, done_pub_;
  ros::ServiceServer start_srv_;
  ros::Timer line_timer_, idle_timer_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
};

}  // namespace sim_ros
}  // namespace coop_mapping
