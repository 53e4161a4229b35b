// The master's exploration loop without ROS: the general approach (thesis 4.3.1, Fig. 4.6) and
// the master approach (4.3.2, Fig. 4.7; 5.2.1 Fig. 5.2) of one master robot, with an injected
// clock (`now`, seconds; the node passes ros::Time::now(), a test its own script time).
//
//   WAIT_INPUT -> SWEEPING (360 deg turn in place, stereo captures, edge map of the scanning
//   position) -> PLANNING (frontiers, eq. 4.1-4.7 under the 5.4 strategy, acknowledgement of the
//   target) -> NAVIGATING (path follower; early arrival, blocked path, stuck, blocked, time
//   budget) -> SWEEPING ... ; WAITING when every region is reserved by a peer; DONE when no
//   reachable region is left (planned again every 10 s: a peer's edge map may open one).
//
// Inputs are method calls (pose, odometry, scans or the grid, landmarks, the peers' positions,
// acknowledgements, edge maps and planned scans, the slaves' positions and reports, the team
// status); outputs go to an outbox the caller drains after each call (velocity command, stereo
// captures, acknowledgements, edge maps, positions, task lists for the slaves, the new plan,
// state changes with their reason) and to the log sink (the lines master_explorer logs).
// Owns the grid, the ExplorationPlanner with its strategy, the path follower and the scan
// places for the slaves (MasterScanPlanning). The ROS wiring: ros/exploration_master_explorer.h.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coop_mapping/exploration/log_line.h"
#include "coop_mapping/exploration/master_scan_planning.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/path_follower.h"
#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/exploration/strategy.h"
#include "coop_mapping/navigation/navigation_supervisor.h"
#include "coop_mapping/navigation/obstacle_memory.h"

namespace coop_mapping {
namespace exploration {

enum class MasterState { WAIT_INPUT, SWEEPING, PLANNING, NAVIGATING, WAITING, DONE };
/// @brief "wait_input", "sweeping", ... (the names of the node's log lines and status).
const char* masterStateName(MasterState s);

/// The master's navigation supervision (Fig. 4.6 "navigate to the target" with the checks
/// beyond the thesis): its constants.
struct MasterNavParams {
  double timeout_factor = 3.0;    ///< budget = path length / max_linear * factor + 30 s
  double blocked_timeout = 15.0;  ///< s stopped for an obstacle / robot in front: failure
  double stuck_timeout = 20.0;    ///< s (driven) without 0.3 m of progress: failure + back-off
  /// Replans of one target because its path ran into a newly seen obstacle: after this many
  /// since the last target reached (targets within 2 m count as the same) the target is
  /// blacklisted, so a frontier that is never reachable cannot hold a master forever.
  int max_blocked_replans = 4;
  /// Beyond the thesis: blocked for blocked_timeout by a wall (the return in the front box is
  /// Occupied in the grid, no robot within 1 m of it), the master's planner keeps its paths
  /// this far (m) from the point 0.45 m ahead of where it stood (ExplorationPlanner::addNoGo)
  /// until the blacklist is forgiven: the next target is not tried through the same gap.
  /// 0: off.
  double no_go_radius = 0.25;
  double early_arrival_radius = 0.6;  ///< no frontier cell this close to the target: arrived
  /// Control ticks further apart than this (the caller did not run while the clock went on)
  /// do not count towards the stuck / blocked / navigation / sweep timeouts.
  double control_gap = 1.0;
  double driver_max_step = 0.2;  ///< driven time per odometry message at most (s)
  /// Beyond the thesis: a master that is done makes room for the slaves, which still drive to
  /// their scan places: it drives to the reachable cell with the most clearance (the widest
  /// spot) within this path length (m) and parks there, not where it stopped -- often the
  /// middle of a corridor, which a slave cannot pass (coop_sim --model robots: slaves backing
  /// off a parked master for 500 s). 0: it stops where it is.
  double park_radius = 0.0;
  /// m the parking place keeps from every robot it knows of (slaves, peers) and from its open
  /// scan places: a master parked beside a scanning slave is in its range image (the willow
  /// crop: model error 7 cm mean, p95 0.45 m, with master1 parked 0.6 m from slave1's scan).
  double park_keep_away = 3.0;
};

struct MasterLoopParams {
  std::string robot;
  std::vector<std::string> peers;                               ///< the other masters
  std::vector<std::string> slaves;                              ///< our slaves
  std::map<std::string, std::vector<std::string>> peer_slaves;  ///< taken over when a peer is down
  Pose2D start_pose;  ///< map frame (allocation's exploration start)
  GridParams grid;
  bool grid_grow = true;       ///< the grid grows with what is seen
  double growth_chunk = 20.0;  ///< metres added per side at a time
  double max_size = 600.0;     ///< no side grows beyond this (metres)
  double max_insert_range = 8.0;
  PlannerParams planner;
  StrategyParams strategy;
  FollowerParams follower;
  MasterNavParams nav;
  ScanPlanningParams scan_planning;
  double coordination_range = 4.0;
  double sweep_speed = 0.8;
  double sweep_angle = 2.0 * 3.14159265358979323846;
  int stereo_captures = 4;
  int blacklist_retries = 2;  ///< forgiveness rounds of the blacklist before done
  double wait_period = 3.0;
  double ack_refresh = 15.0;
  double reservation_timeout = 60.0;
  double task_spacing = 3.0;
  double trail_clear_radius = 0.45;
  /// m: when the master plans, Occupied cells whose centre is this close to a known robot
  /// (the peers, our slaves) count as free: a slave scanning in a doorway is no wall, and the
  /// frontier behind it is not "unreachable" (the follower stops for the robot, and a path
  /// blocked beside a known robot does not count towards giving its target up). The body is
  /// 0.40 m; a wall beside it is at least 0.40 m + half a cell away (0.5 m at 0.2 m cells), so
  /// 0.5 frees the body, not the wall. 0 = off (the default: measured in coop_sim only).
  double plan_robot_free_radius = 0.0;
  /// s the follower keeps the laser returns within 1.2 m (ObstacleMemory; 0: the last scan)
  double obstacle_memory = 0.0;
  bool centralized = false;  ///< slave strategy: Alg. 5.2 lists computed here (else distributed)
};

/// Position ID 1 (the acknowledgement, Fig. 5.2): the sender's target and strategy events.
struct Acknowledgement {
  double stamp = 0.0;  ///< the sender's clock
  Point2D target;      ///< the target (or the sender's position when release)
  std::vector<StrategyEvent> events;
  bool release = false;  ///< the sender holds no target now
};

struct Velocity {
  double linear = 0.0;
  double angular = 0.0;
};

struct StateChange {
  MasterState from = MasterState::WAIT_INPUT;
  MasterState to = MasterState::WAIT_INPUT;
  std::string reason;
};

/// A slave's command packet (Fig. 5.3, position ID 2): its task list (all tasks, or its own
/// when the master allocates them).
struct SlaveCommand {
  std::string slave;
  std::vector<ScanTask> tasks;
};

struct TaskListOut {
  double stamp = 0.0;
  std::vector<ScanTask> tasks;  ///< the master's whole list
  std::vector<SlaveCommand> commands;
  Point2D master_position;  ///< where the master is (0, 0 when unknown)
};

/// What the loop wants sent / done; drained by the caller (takeOutbox()).
struct MasterOutbox {
  std::optional<Velocity> cmd;  ///< a command this tick (zero = stop)
  int stereo_captures = 0;      ///< captures to trigger now
  std::vector<StateChange> state_changes;
  /// Acknowledgements to every peer in `ack_to` (the peers up when it was made).
  std::vector<std::pair<Acknowledgement, std::vector<std::string>>> acks;
  /// Edge maps (map ID 0) + their scanning position (ID 3) to the peers up.
  std::vector<std::pair<EdgeMapData, std::vector<std::string>>> edge_maps;
  std::optional<std::pair<Pose2D, std::vector<std::string>>> actual_position;  ///< ID 0
  /// Our planned scan places for the peers (ID 3, master_scan_planning.h): our pose, the tasks.
  std::optional<std::pair<Pose2D, std::vector<ScanTask>>> scan_places;
  std::vector<std::string> scan_places_to;
  std::optional<TaskListOut> task_list;
  bool new_plan = false;                     ///< lastPlan() changed (frontiers to show)
  std::optional<std::vector<Point2D>> path;  ///< the path of a new target
};

class MasterExplorationLoop {
 public:
  /// @brief `params` must be valid (the node validates them; an unknown strategy name gives
  /// the frontier strategy and one error line).
  MasterExplorationLoop(const MasterLoopParams& params, LogSink log = nullptr);
  ~MasterExplorationLoop();

  // ------------------------------------------------------------------------------ inputs
  /// @brief The control step (every 0.1 s): `pose` = the robot's map pose now (nullopt: none).
  void tick(double now, const std::optional<Pose2D>& pose);
  /// @brief Odometry (odom frame) with its stamp: driven time and progress (see navigate()).
  void onOdometry(const Pose2D& odom_pose, double stamp, double now);
  /// @brief A laser scan taken at `laser_pose` (map frame); `base_pose` the robot's pose now.
  void onScan(const Pose2D& laser_pose, const LaserScan2D& scan,
              const std::optional<Pose2D>& base_pose, double now);
  /// @brief Replaces the grid (a map input as a whole; tests). False (and one line) when empty.
  bool setGrid(const OccupancyGrid& grid);
  /// @brief The feature map's landmarks (eq. 4.3); new ones are FEATURE_EXTRACTED events.
  void onLandmarks(const std::vector<Landmark2D>& landmarks, double now);
  /// @brief True when `name` is one of our slaves or a peer's slave.
  bool isSlave(const std::string& name) const;
  bool isPeer(const std::string& name) const;
  /// @brief A slave's actual position (ID 0).
  void onSlavePosition(const std::string& slave, const Point2D& p);
  /// @brief A slave's acknowledgement (ID 1): its tasks; those FAILED are failed for good.
  void onSlaveReport(const std::string& slave, const std::vector<ScanTask>& tasks);
  /// @brief A peer master's actual position (ID 0).
  void onPeerPose(const std::string& peer, const Pose2D& pose, double now);
  /// @brief A peer master's acknowledgement (ID 1).
  void onPeerAcknowledgement(const std::string& peer, const Acknowledgement& ack, double now);
  /// @brief A peer master's planned scan places (ID 3).
  void onPeerScanPlaces(const std::string& peer, const std::vector<ScanTask>& tasks);
  /// @brief A peer master's edge map (map ID 0): fused into the grid (5.2.1).
  void onPeerEdgeMap(const std::string& peer, const EdgeMapData& edge_map);
  /// @brief A scan result relayed to us (its task is done).
  void onScanResult(const std::string& master, uint32_t task_id);
  /// @brief The coordinator's team status: (robot, up) pairs.
  void onTeamStatus(const std::vector<std::pair<std::string, bool>>& robots, double now);
  /// @brief Every position period: our actual position, the acknowledgement refresh.
  void onPositionTimer(double now);
  /// @brief Every edge-map period while navigating: the latest scan's edge map.
  void onEdgeMapTimer(double now);
  /// @brief Every 5 s: view planning of scan places, the task lists when they changed.
  void onTaskTimer(double now);
  /// @brief The task lists when they changed (no coordinator: published locally).
  void sendTasksIfDirty(double now);
  /// @brief A command packet could not be sent: the lists go out again later.
  void markTasksDirty() { tasks_dirty_ = true; }

  // ----------------------------------------------------------------------------- outputs
  MasterOutbox takeOutbox();
  const MasterOutbox& outbox() const { return out_; }

  // ------------------------------------------------------------------------------- state
  MasterState state() const { return state_; }
  const std::string& detail() const { return detail_; }
  int step() const { return step_; }
  bool hasTarget() const { return has_target_; }
  const Point2D& target() const { return target_; }
  const std::vector<ScanTask>& tasks() const { return tasks_; }
  const std::vector<std::string>& slaves() const { return params_.slaves; }
  const OccupancyGrid& grid() const { return *grid_; }
  const PlanResult& lastPlan() const { return last_plan_; }
  ExplorationPlanner& planner() { return *planner_; }
  const MasterLoopParams& params() const { return params_; }
  bool peerUp(const std::string& peer) const;

 private:
  struct Peer;
  struct NavSupervision;
  void log(LogLevel level, const std::string& text, double throttle = 0.0, const char* key = "");
  void setState(MasterState s, const std::string& detail);
  void stop() { out_.cmd = Velocity{}; }
  void startSweep(double now);
  void sweep(double now);
  void plan(double now);
  bool planNoTarget(double now, bool was_done, const StrategyInput& in);
  void navigate(double now);
  /// The path ahead runs into an inflated obstacle; *where: the first such path point.
  bool pathBlocked(const Pose2D& pose, double now, Point2D* where = nullptr);
  void fail(const std::string& why);
  void shiftTimers(double gap);
  void sendAcknowledgement(const std::vector<StrategyEvent>& events, double now);
  void sendEdgeMap();
  std::vector<std::string> peersUp() const;
  /// Positions of the peers that are up and reported a pose within the last 5 s.
  std::vector<Point2D> recentPeerPositions(double now) const;
  /// Those and our slaves' last reported positions.
  std::vector<Point2D> knownRobotPositions(double now) const;
  void recordTask(double now);
  void planScanPlaces(double now);
  void sendTasksToSlaves(double now);
  void allocateCentralized(TaskListOut* list);
  std::vector<Reservation> reservations(double now) const;
  void ensureGridContains(const Point2D& lo, const Point2D& hi);
  void clearRobotTrail(const std::string& robot, const Point2D& p);
  void clearOwnTrail(const Point2D& near, double range);
  bool odomFresh(double now) const;
  double elapsed(double since, double driven_since, double now) const;
  Pose2D progressPose(const Pose2D& pose, double now) const;
  navigation::ProgressClock progressClock(double now) const;
  /// The nearest laser return in the front box: where, and what the grid and the robots are there.
  std::string frontDetail(double now) const;
  /// The nearest laser return in the front box (base frame; nullptr: none), and in the map
  /// frame in *world.
  const Point2D* nearestFrontReturn(Point2D* world) const;
  /// After a blocked timeout: a no-go place for the planner when a wall blocked (no_go_radius).
  void blockedByAWall(double now);
  void startParking(double now);
  void parkStep(double now);

  MasterLoopParams params_;
  LogSink log_;
  MasterOutbox out_;
  double speed_ = 0.3;
  std::unique_ptr<OccupancyGrid> grid_;
  std::unique_ptr<ExplorationPlanner> planner_;
  navigation::NavigationSupervisor supervisor_;
  Velocity last_cmd_;  // the last navigation command (for the stuck line)
  std::unique_ptr<MasterScanPlanning> scan_planning_;
  std::vector<Cell> inflation_;  // inflationOffsets() of the traversability
  bool grid_clipped_warned_ = false;

  MasterState state_ = MasterState::WAIT_INPUT;
  std::string detail_;
  bool have_scan_ = false, have_pose_ = false;
  Pose2D pose_;
  // odometry: pose, driven time (see onOdometry())
  bool have_odom_ = false, odom_stamped_ = false;
  Pose2D odom_pose_;
  double last_odom_stamp_ = 0.0, last_odom_received_ = -1e18, driven_s_ = 0.0;
  // control gaps
  bool controlled_ = false;
  double last_control_ = 0.0, control_gap_total_ = 0.0;
  int control_gaps_ = 0;
  std::vector<Point2D> obstacles_base_;         // last scan end points, base frame
  navigation::ObstacleMemory obstacle_memory_;  // the last seconds' end points (the follower)
  EdgeMapData sweep_edges_, drive_edges_;
  bool have_landmarks_ = false;
  std::vector<Landmark2D> landmarks_;
  size_t landmarks_seen_ = 0;
  std::map<std::string, Peer> peers_;
  std::map<std::string, Point2D> last_reported_;
  std::deque<Point2D> own_trail_;
  double last_ack_sent_ = 0.0;
  // sweep
  double sweep_turned_ = 0.0, sweep_last_yaw_ = 0.0, sweep_start_ = 0.0;
  // a sweep whose turn is held (the body against a jamb): the other way, then ended (sweep())
  bool parking_ = false;  // DONE: driving to the parking place (park_radius)
  double sweep_dir_ = 1.0, sweep_check_time_ = 0.0, sweep_check_driven_ = 0.0,
         sweep_check_turned_ = 0.0;
  int captures_done_ = 0;
  // navigation
  bool has_target_ = false;
  Point2D target_;
  PlanResult last_plan_;
  std::unique_ptr<NavSupervision> nav_;
  int blacklist_retries_done_ = 0;
  int step_ = 0;
  double wait_until_ = 0.0;
  // tasks for the slaves
  std::vector<ScanTask> tasks_;
  uint32_t next_task_id_ = 1;
  bool tasks_dirty_ = false;
  std::map<std::string, Point2D> slave_positions_;
};

}  // namespace exploration
}  // namespace coop_mapping
