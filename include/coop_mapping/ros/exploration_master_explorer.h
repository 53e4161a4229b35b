// master_explorer: one master robot exploring with the general approach (thesis 4.3.1,
// Fig. 4.6) and the master approach (4.3.2, Fig. 4.7, 5.2.1 Fig. 5.2) over the ROS-free
// coop_exploration library. See doc/exploration.md for topics and parameters.
//
//   scan, odom (+ tf map -> <ns>/odom)  ->  occupancy grid (4.2.1)
//   SWEEP (360 deg turn in place) -> PLAN (frontiers, eq. 4.1-4.7 under the 5.4 strategy)
//   -> NAVIGATE (path follower on cmd_vel) -> SWEEP ... -> DONE when no region is left.
//   Through the coordinator: position ID 1 (destination = acknowledgement, carrying strategy
//   events), ID 0 (actual position), map ID 0 (edge map) + ID 3 (scanning position) to the
//   other master; command packets (ID 2 + FB map + OG map) to the slaves.
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/Task.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/path_follower.h"
#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/protocol/frame.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace coop_mapping {
class CoordinatorClient;

namespace exploration_ros {
class MasterScanPlanning;

class MasterExplorer {
 public:
  MasterExplorer(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~MasterExplorer();
  /// @brief False when a parameter was invalid (the node exits with an error).
  bool ok() const { return ok_; }

 private:
  enum class State { WAIT_INPUT, SWEEPING, PLANNING, NAVIGATING, WAITING, DONE };
  struct Peer {
    std::string name;
    bool up = true;
    bool seen_up = false;  ///< reported up once: a peer not started yet is not "down" (3.2)
    bool has_target = false;
    exploration::Point2D target;
    bool has_pose = false;
    exploration::Pose2D pose;
    ros::Time pose_stamp;
    ros::Time ack_stamp;     ///< sender's stamp of the newest acknowledgement applied
    ros::Time ack_received;  ///< when it arrived (reservations expire without refresh)
  };

  bool readParameters();
  // inputs
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void processScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void processPendingScans();
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onFeatureMap(const FeatureMap::ConstPtr& msg);
  void onPeerPosition(const std::string& source, protocol::PositionId id, const Position& p);
  void onPeerEdgeMap(const std::string& source, const EdgeMap& m);
  void onTeamStatus(const TeamStatus& s);
  // the Fig. 4.6 loop
  void onControl(const ros::TimerEvent&);
  void onPublish(const ros::TimerEvent&);
  void startSweep();
  void plan();
  void navigate();
  void fail(const std::string& why);
  void setState(State s, const std::string& detail);
  void stop();
  // master approach
  void sendAcknowledgement(const std::vector<exploration::StrategyEvent>& events);
  void sendEdgeMap();
  void sendActualPosition();
  void applyEvents(const std::vector<exploration::StrategyEvent>& events,
                   const std::string& source);
  void recordTask();
  void planScanPlaces();
  void sendTasksToSlaves();
  // helpers
  bool currentPose(exploration::Pose2D* pose) const;
  bool laserPose(const ros::Time& stamp, const std::string& frame, exploration::Pose2D* pose) const;
  std::vector<exploration::Reservation> reservations() const;
  bool targetConflicts(const exploration::Point2D& t) const;
  void publishFrontiers(const exploration::PlanResult& r);
  void publishPlan(const std::vector<exploration::Point2D>& path);
  void publishStatus();
  void publishGrid();
  void shiftTimers(double gap);
  double elapsed(const ros::Time& since, double driven_since) const;
  exploration::Pose2D progressPose(const exploration::Pose2D& tf_pose) const;
  /// Odometry heard within the last 5 s (then progress and timeouts use it).
  bool odomFresh() const;
  void clearRobotTrail(const std::string& robot, const exploration::Point2D& p);
  void clearOwnTrail(const exploration::Point2D& near, double range);
  uint8_t stateCode() const;

  ros::NodeHandle nh_, pnh_;
  bool ok_ = false;
  // parameters
  std::string robot_, map_frame_, base_frame_, odom_frame_, localization_;
  std::vector<std::string> peers_, slaves_;
  std::map<std::string, std::vector<std::string>> peer_slaves_;
  std::string coordinator_ns_;
  bool use_coordinator_ = true;
  double max_insert_range_ = 8.0;
  bool grid_grow_ = true;            ///< ~grow: the grid grows with what is seen (no size needed)
  double grid_growth_chunk_ = 20.0;  ///< ~growth_chunk: metres added per side at a time
  double grid_max_size_ = 600.0;     ///< ~max_size: no side grows beyond this (metres)
  bool grid_clipped_warned_ = false;
  /// Grows the grid (when ~grow) so that the box [lo, hi] plus a margin lies inside it.
  void ensureGridContains(const exploration::Point2D& lo, const exploration::Point2D& hi);
  double coordination_range_ = 4.0;
  double sweep_speed_ = 0.8;
  double sweep_angle_ = 2.0 * M_PI;
  int stereo_captures_ = 4;
  double nav_timeout_factor_ = 3.0;
  double blocked_timeout_ = 15.0;
  double stuck_timeout_ = 20.0;
  // Replans of one target because its path ran into a newly seen obstacle: after
  // max_blocked_replans_ in a row (targets within 2 m count as the same) the target is
  // blacklisted, so a frontier that is never reachable cannot hold a master forever.
  int max_blocked_replans_ = 4;
  int blacklist_retries_ = 2,
      blacklist_retries_done_ = 0;  // see plan(): blacklist forgiven when done
  int blocked_replans_ = 0;
  bool has_blocked_target_ = false;
  exploration::Point2D blocked_target_{0, 0};
  double wait_period_ = 3.0;
  double position_period_ = 2.0;
  double ack_refresh_ = 15.0;
  double reservation_timeout_ = 60.0;
  ros::Time last_ack_sent_;
  double edge_map_period_ = 2.0;
  double task_spacing_ = 3.0;
  // Grid publication (1 Hz sim) at most every grid_wall_period_ wall s: at 20-40x real time
  // the 650 x 650 grid went out 20-40 times a wall second to the monitor and map fusion.
  double grid_wall_period_ = 0.5;
  ros::WallTime last_grid_wall_, count_wall_;
  size_t open_cells_ = 0, unknown_cells_ = 0;
  // Control ticks further apart than control_gap_ sim s (the node did not run while the clock
  // went on: a loaded machine) do not count towards the stuck / blocked / navigation / sweep
  // timeouts: nobody commanded the robot then.
  double control_gap_ = 1.0;
  ros::Time last_control_;
  int control_gaps_ = 0;
  // Driven time (odometry stamps, at most driver_max_step_ per message): see onOdom().
  double driver_max_step_ = 0.2;
  double driven_s_ = 0.0, progress_driven_ = 0.0, nav_start_driven_ = 0.0;
  ros::Time last_odom_stamp_, last_odom_received_;
  double control_gap_total_ = 0.0;
  // Floor the robots' bodies covered is free (OccupancyGrid::clearTrail): other robots' reported
  // positions and our own recent path (the peer's edge maps show our body where it was).
  double trail_clear_radius_ = 0.45;
  std::map<std::string, exploration::Point2D> last_reported_;
  std::deque<exploration::Point2D> own_trail_;
  std::vector<exploration::Cell> inflation_;  // inflationOffsets() of the traversability
  double early_arrival_radius_ = 0.6;
  double min_step_before_sweep_ = 0.0;
  std::string slave_strategy_ = "distributed";
  double speed_ = 0.3;
  exploration::Pose2D start_pose_;
  exploration::GridParams grid_params_;
  exploration::PlannerParams planner_params_;
  exploration::StrategyParams strategy_params_;
  exploration::FollowerParams follower_params_;

  // state
  std::unique_ptr<exploration::OccupancyGrid> grid_;
  std::unique_ptr<exploration::ExplorationPlanner> planner_;
  exploration::PathFollower follower_;
  std::unique_ptr<CoordinatorClient> client_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  State state_ = State::WAIT_INPUT;
  std::string detail_;
  bool have_scan_ = false, have_odom_ = false;
  exploration::Pose2D odom_pose_;
  std::deque<sensor_msgs::LaserScan::ConstPtr> pending_scans_;
  std::vector<exploration::Point2D> obstacles_base_;  // last scan end points, base frame
  exploration::EdgeMapData sweep_edges_, drive_edges_;
  bool have_landmarks_ = false;
  std::vector<exploration::Landmark2D> landmarks_;
  FeatureMap feature_map_;
  size_t landmarks_seen_ = 0;
  std::map<std::string, Peer> peer_state_;
  std::vector<exploration::StrategyEvent> pending_events_;
  // sweep
  double sweep_turned_ = 0.0, sweep_last_yaw_ = 0.0;
  int captures_done_ = 0;
  ros::Time sweep_start_;
  // navigation
  bool has_target_ = false;
  exploration::Point2D target_;
  exploration::PlanResult last_plan_;
  ros::Time nav_start_, blocked_since_, last_progress_check_, progress_time_, backup_until_;
  exploration::Pose2D progress_pose_;
  double nav_budget_ = 0.0;
  int step_ = 0;
  ros::Time wait_until_;
  // tasks for the slaves
  std::vector<Task> tasks_;
  std::unique_ptr<MasterScanPlanning> scan_planning_;  // the places of tasks_ (view planning)
  uint32_t next_task_id_ = 1;
  bool tasks_dirty_ = false;
  std::map<std::string, exploration::Point2D> slave_positions_;
  bool done_reported_ = false;

  ros::Subscriber scan_sub_, odom_sub_, feature_sub_;
  ros::Publisher cmd_pub_, grid_pub_, frontier_pub_, plan_pub_, status_pub_, task_pub_,
      scan_results_pub_;
  ros::ServiceClient capture_client_;
  ros::Timer control_timer_, publish_timer_, position_timer_, edge_timer_, task_timer_;
};

}  // namespace exploration_ros
}  // namespace coop_mapping
