// slave_agent: one per slave robot (thesis 4.3.3, Fig. 4.8; 5.5). Receives the master's
// command packet (task list + FB map + OG map) through the coordinator, takes its list
// (centralized, Alg. 5.2 done by the master) or negotiates it with the other slaves
// (distributed, Alg. 5.3 + reservations/acks, allocation/negotiation.h), plans on the received
// grid with the distance transform (eq. 4.1, coop_exploration), drives with the pure-pursuit
// follower on cmd_vel yielding to higher-priority robots, scans at the place with RoSi
// (rosi/scan + rosi/scan_done), sends the range image with its scanning pose to its master
// (map ID 3), acknowledges the task (position ID 1) and repeats until no task is left.
// Publishes status (RobotStatus) and plan (nav_msgs/Path).
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/Position.h"
#include "coop_mapping/RosiScanStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/allocation/negotiation.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/path_follower.h"
#include "coop_mapping/ros/allocation_localization.h"
#include "coop_mapping/ros/coordinator_client.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace coop_mapping {

class SlaveAgent {
 public:
  /// @brief Reads the parameters (private handle) and wires topics (relative handle).
  SlaveAgent(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~SlaveAgent();
  /// @brief False when a required parameter was invalid (the node then shuts down).
  bool ok() const { return ok_; }

 private:
  struct Params;
  enum class State { IDLE, NAVIGATING, SCANNING, DONE };

  bool readParameters(ros::NodeHandle& pnh);
  // Coordinator callbacks.
  void onPosition(const std::string& source, protocol::PositionId id, const Position& p);
  void onGrid(const std::string& source, const nav_msgs::OccupancyGrid& grid);
  void onTeamStatus(const TeamStatus& status);
  // Robot topics.
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onLaser(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onScanDone(const ScanResult::ConstPtr& msg);
  void onScanStatus(const RosiScanStatus::ConstPtr& msg);
  // Timers.
  void onControl(const ros::TimerEvent&);
  void onStatusTimer(const ros::TimerEvent&);
  void onPositionTimer(const ros::TimerEvent&);

  bool currentPose(exploration::Pose2D* pose);
  void maybeStartCommand(const ros::Time& now);
  void flushNegotiator(double now);
  void startNextTask(const exploration::Pose2D& pose);
  bool planTo(const exploration::Pose2D& pose, const allocation::Point2& goal, bool avoid_robots);
  void startScan();
  void sendPendingScan(const ros::Time& now);
  bool turnToLandmark(const exploration::Pose2D& pose, const ros::Time& now);
  void finishTask(bool success, const std::string& why);
  double travelCost(const allocation::Point2& a, const allocation::Point2& b);
  const exploration::DistanceTransform* transformFrom(const exploration::Cell& c);
  std::vector<exploration::Point2D> higherPriorityRobots() const;
  int priorityOf(const std::string& robot) const;
  void stop();
  void publishStatus();

  std::unique_ptr<Params> p_;
  bool ok_ = false;
  ros::NodeHandle nh_;
  std::unique_ptr<CoordinatorClient> client_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher cmd_pub_, status_pub_, plan_pub_;
  ros::Subscriber odom_sub_, laser_sub_, scan_done_sub_, scan_status_sub_;
  ros::ServiceClient scan_client_;
  ros::Timer control_timer_, status_timer_, position_timer_;

  // Localization (EKF in localization mode via tf; scan poses from its frame poses).
  std::unique_ptr<SlaveLocalization> localization_;
  std::optional<nav_msgs::Odometry> odom_;
  std::string pose_source_;  ///< "tf" or "odom" (logged when it changes)
  // Obstacles from the laser, robot frame.
  std::vector<exploration::Point2D> obstacles_;
  double laser_offset_x_ = 0.0;
  bool laser_offset_known_ = false;

  // Maps and planning.
  std::optional<exploration::OccupancyGrid> grid_;
  std::map<int, exploration::DistanceTransform> dt_cache_;
  exploration::PathFollower follower_;

  // Command and negotiation.
  std::vector<Task> pending_command_;
  ros::Time command_time_;
  bool command_pending_ = false;
  std::unique_ptr<allocation::Negotiator> negotiator_;
  std::map<uint32_t, Task> tasks_;
  std::map<std::string, allocation::Point2> robot_positions_;  ///< actual positions (ID 0)
  std::map<std::string, ros::Time> robot_seen_;
  std::map<std::string, ros::WallTime> down_since_;
  // Master failure (3.2): once our master, seen up before, stays declared down for down_grace,
  // scans and acknowledgements go to the surviving master (relay_master_), which took over its
  // slaves; the scans sent to the failed master lately are sent again (ScanResult.master keeps
  // naming the owner, so map_fusion fuses each task once).
  std::string masterNow() const { return relay_master_.empty() ? p_master_name_ : relay_master_; }
  std::string p_master_name_, relay_master_;
  bool master_seen_up_ = false;
  ros::WallTime master_down_since_;
  std::vector<ScanResult> recent_scans_;  ///< the last few scans sent to the own master

  // Execution.
  State state_ = State::IDLE;
  std::optional<uint32_t> current_;
  allocation::Point2 goal_;
  double goal_radius_ = 1.0;  ///< m around goal_ searched for a reachable cell (this attempt)
  ros::Time task_start_, scan_start_, blocked_since_, progress_time_;
  exploration::Pose2D progress_pose_;  ///< pose at the last progress (stuck detection)
  bool blocked_ = false;
  ros::Time back_off_until_;
  bool replan_pending_ = false;
  bool faced_ = false;                  ///< turned towards a known landmark at this place
  std::optional<double> face_heading_;  ///< heading to turn to before the scan
  ros::Time face_start_;                ///< task_start_ of the place the heading was chosen for
  ros::Time face_turn_start_;
  std::optional<ScanResult> pending_scan_;  ///< RoSi result waiting for its EKF scan pose
  ros::Time pending_scan_since_;
  int scan_attempts_ = 0;
  uint32_t scan_id_ = 0;      ///< RoSi scan id of the current attempt
  ros::Time scan_retry_at_;   ///< no new scan attempt before this
  ros::Time scan_first_try_;  ///< first rosi/scan request at the current place
  uint32_t tasks_done_ = 0;
  uint32_t handovers_ = 0;  ///< tasks handed to idle peers (4.3.3)
  ros::Time last_handover_check_;
  std::set<uint32_t> handed_to_me_;  ///< tasks idle-me got from a busy peer
  // Retries (issue 10 robustness): a failed task (no path, navigation timeout, scan failure)
  // stays ours and is tried again after the other tasks, once a new grid arrived or
  // retry_interval passed, up to max_task_attempts; then it is handed to a live peer
  // (Negotiator::handBack) or, with none, reported failed to the master.
  struct Retry {
    int attempts = 0;       ///< failed attempts so far
    ros::Time failed_at;    ///< sim time of the last failure
    uint64_t grid_seq = 0;  ///< grid_seq_ at the last failure
    std::string why;
  };
  std::map<uint32_t, Retry> retries_;
  uint64_t grid_seq_ = 0;         ///< grids received so far (a map update)
  uint32_t retries_started_ = 0;  ///< attempts after a failure (status detail "retries N")
  std::set<uint32_t> given_up_;   ///< tasks this slave handed back or reported failed
  std::vector<uint32_t> failed_;  ///< tasks reported failed to the master (final)
  void giveUp(uint32_t id, const std::string& why);
  std::string detail_;
};

}  // namespace coop_mapping
