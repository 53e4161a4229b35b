// odete_sim: the simulated Odete2 driver of one robot (issue 3). Thin ROS wrapper over the
// sim library: differential drive + odometry (eq. A.4-A.8), SICK LMS200 planar scan
// (Table B.3), Bumblebee stereo pair (Table B.1), ground truth. See doc/sim.md.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <diagnostic_updater/update_functions.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_srvs/Trigger.h>

#include <memory>
#include <random>
#include <string>

#include "coop_mapping/ros/sim_common.h"
#include "coop_mapping/sim/diff_drive.h"
#include "coop_mapping/sim/lms200.h"
#include "coop_mapping/sim/renderer.h"

namespace coop_mapping {
class RobotModel;
}

namespace tf2_ros {
class TransformBroadcaster;
}  // namespace tf2_ros

namespace coop_mapping {
namespace sim_ros {

class OdeteSim {
 public:
  OdeteSim(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~OdeteSim();
  /// @brief False when the parameters, world or URDF could not be loaded (node exits 1).
  bool ok() const { return ok_; }

 private:
  bool readParameters();
  void onCmdVel(const geometry_msgs::Twist::ConstPtr& msg);
  void onStep(const ros::TimerEvent& e);
  void onScan(const ros::TimerEvent& e);
  void publishOdometry(const ros::Time& stamp);
  bool collides(const sim::Pose2& p, std::string* what) const;
  bool setupStereo(const RobotModel& model);
  void onStereo(const ros::TimerEvent& e);
  bool onCapture(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void publishStereo(const ros::Time& stamp);

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  std::string robot_, type_;
  std::string map_frame_, odom_frame_, base_frame_, laser_frame_, left_frame_, right_frame_;
  std::shared_ptr<sim::World> world_;
  MapAnchor anchor_;
  OtherRobots others_;
  sim::RobotShape shape_;
  std::unique_ptr<sim::DiffDrive> drive_;
  std::unique_ptr<sim::Lms200> laser_;
  Eigen::Isometry3d laser_mount_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<sim::StereoRig> stereo_;
  Eigen::Isometry3d left_mount_ = Eigen::Isometry3d::Identity();  ///< base_link -> left optical
  sim::RenderOptions render_opt_;
  sim::RenderOutput left_img_, right_img_;
  sensor_msgs::CameraInfo left_info_, right_info_;
  uint32_t frame_count_ = 0;

  sim::Pose2 true_pose_, start_pose_;
  double cmd_v_ = 0.0, cmd_w_ = 0.0;
  ros::Time last_cmd_, last_step_;
  double cmd_timeout_ = 0.5;
  double scan_period_ = 0.1;
  double gt_period_ = 0.05;
  ros::Time last_gt_;
  bool in_collision_ = false;
  bool publish_map_to_odom_ = false;
  bool publish_initial_pose_ = false;  ///< latched `initialpose`: the start pose in the map frame
  bool publish_tf_ = true;

  ros::Subscriber cmd_sub_;
  ros::Publisher odom_pub_, gt_pub_, scan_pub_, collision_pub_, initial_pub_;
  ros::Publisher left_pub_, right_pub_, left_info_pub_, right_info_pub_;
  ros::ServiceServer capture_srv_;
  ros::Timer step_timer_, scan_timer_, stereo_timer_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  // /diagnostics: odom and scan rates against the configured ones (+-10 %, sim time), and
  // the body's collision state.
  std::unique_ptr<diagnostic_updater::Updater> diag_;
  std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic> odom_diag_, scan_diag_;
  double odom_rate_ = 50.0, scan_rate_ = 10.0;
  ros::Timer diag_timer_;
};

}  // namespace sim_ros
}  // namespace coop_mapping
