// slave_agent: one per slave robot (thesis 4.3.3, Fig. 4.8; 5.5). Receives the master's
// command packet (task list + FB map + OG map) through the coordinator, takes its list
// (centralized, Alg. 5.2 done by the master) or negotiates it with the other slaves
// (distributed, Alg. 5.3 + reservations/acks, allocation/negotiation.h), plans on the received
// grid with the distance transform (eq. 4.1, coop_exploration), drives with the pure-pursuit
// follower on cmd_vel yielding to higher-priority robots, scans at the place with RoSi
// (rosi/scan + rosi/scan_done), sends the range image with its scanning pose to its master
// (map ID 3), acknowledges the task (position ID 1) and repeats until no task is left.
// Publishes status (RobotStatus) and plan (nav_msgs/Path). The decisions are
// allocation::SlaveTaskExecutor's (ROS-free, slave_task_executor.h); this class is the ROS
// wiring: parameters, subscriptions, publishers, tf, message conversions.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/Position.h"
#include "coop_mapping/RosiScanStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/allocation/slave_task_executor.h"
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

  bool readParameters(ros::NodeHandle& pnh);
  // Coordinator callbacks.
  void onPosition(const std::string& source, protocol::PositionId id, const Position& p);
  void onGrid(const std::string& source, const nav_msgs::OccupancyGrid& grid);
  void onTeamStatus(const TeamStatus& status);
  // Robot topics.
  void onLaser(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onScanDone(const ScanResult::ConstPtr& msg);
  void onScanStatus(const RosiScanStatus::ConstPtr& msg);
  // Timers.
  void onControl(const ros::TimerEvent&);
  void onStatusTimer(const ros::TimerEvent&);
  void onPositionTimer(const ros::TimerEvent&);

  /// Carries the executor's outbox out (commands, messages, acks, scan requests, plans, logs).
  void drain();
  void requestScan(const allocation::ScanRequest& request);
  void relayTo(const std::string& survivor);
  void sendPendingScan(const ros::Time& now);

  std::unique_ptr<Params> p_;
  bool ok_ = false;
  ros::NodeHandle nh_;
  std::unique_ptr<allocation::SlaveTaskExecutor> executor_;
  std::unique_ptr<CoordinatorClient> client_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher cmd_pub_, status_pub_, plan_pub_;
  ros::Subscriber laser_sub_, scan_done_sub_, scan_status_sub_;
  ros::ServiceClient scan_client_;
  ros::Timer control_timer_, status_timer_, position_timer_;

  // Localization (EKF in localization mode via tf, else odometry; scan poses from the EKF's
  // frame poses).
  std::unique_ptr<SlaveLocalization> localization_;
  // Obstacles from the laser, robot frame.
  std::vector<exploration::Point2D> obstacles_;
  double laser_offset_x_ = 0.0;
  bool laser_offset_known_ = false;

  std::map<uint32_t, Task> tasks_;  ///< the master's task messages (for the acks)
  // Master failure (3.2): once the executor relays to the surviving master, the scans sent
  // to the failed master lately are sent again (ScanResult.master keeps naming the owner, so
  // map_fusion fuses each task once).
  std::vector<ScanResult> recent_scans_;  ///< the last few scans sent to the own master
};

}  // namespace coop_mapping
