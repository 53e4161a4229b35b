// master_explorer: one master robot exploring with the general approach (thesis 4.3.1,
// Fig. 4.6) and the master approach (4.3.2, Fig. 4.7, 5.2.1 Fig. 5.2). The decisions are the
// ROS-free exploration::MasterExplorationLoop; this class is its ROS wiring (parameters,
// subscriptions, publishers, tf, message conversions, timers). See doc/exploration.md for
// topics and parameters.
//
//   scan, odom (+ tf map -> <ns>/odom)  ->  occupancy grid (4.2.1)
//   SWEEP (360 deg turn in place) -> PLAN (frontiers, eq. 4.1-4.7 under the 5.4 strategy)
//   -> NAVIGATE (path follower on cmd_vel) -> SWEEP ... -> DONE when no region is left.
//   Through the coordinator: position ID 1 (destination = acknowledgement, carrying strategy
//   events), ID 0 (actual position), map ID 0 (edge map) + ID 3 (scanning position) to the
//   other master; command packets (ID 2 + FB map + OG map) to the slaves.
#pragma once

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <deque>
#include <map>
#include <memory>
#include <string>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/exploration/master_exploration_loop.h"
#include "coop_mapping/protocol/frame.h"
#include "coop_mapping/ros/master_explorer_params.h"
#include "coop_mapping/ros/robot_pose_source.h"

namespace coop_mapping {
class CoordinatorClient;

namespace exploration_ros {

class MasterExplorer {
 public:
  MasterExplorer(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~MasterExplorer();
  /// @brief False when a parameter was invalid (the node exits with an error).
  bool ok() const { return ok_; }

 private:
  // inputs
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void processScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void processPendingScans();
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onFeatureMap(const FeatureMap::ConstPtr& msg);
  void onPeerPosition(const std::string& source, protocol::PositionId id, const Position& p);
  void onPeerEdgeMap(const std::string& source, const EdgeMap& m);
  void onControl(const ros::TimerEvent&);
  void onPublish(const ros::TimerEvent&);
  // outputs: what the loop asked for
  void flush();
  void sendMessages(exploration::MasterOutbox& o);
  void sendTaskLists(const exploration::TaskListOut& out);
  // helpers
  void publishStatus();
  void publishGrid();

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  MasterExplorerConfig cfg_;
  std::string robot_;
  std::unique_ptr<exploration::MasterExplorationLoop> loop_;
  std::unique_ptr<CoordinatorClient> client_;
  std::unique_ptr<RobotPoseSource> poses_;
  std::deque<sensor_msgs::LaserScan::ConstPtr> pending_scans_;
  FeatureMap feature_map_;
  ros::WallTime last_grid_wall_, count_wall_;
  size_t open_cells_ = 0, unknown_cells_ = 0;

  ros::Subscriber scan_sub_, odom_sub_, feature_sub_;
  ros::Publisher cmd_pub_, grid_pub_, frontier_pub_, plan_pub_, status_pub_, task_pub_,
      scan_results_pub_;
  ros::ServiceClient capture_client_;
  ros::Timer control_timer_, publish_timer_, position_timer_, edge_timer_, task_timer_;
};

}  // namespace exploration_ros
}  // namespace coop_mapping
