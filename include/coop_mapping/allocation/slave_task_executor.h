// A slave's work on its task list (thesis 4.3.3, Fig. 4.8; 5.5), ROS-free with an injected
// clock (`now`, s of the robot clock; `wall_now`, s of wall time for the liveness grace): it
// takes the master's command packet (the task list: centralized lists of Alg. 5.2 or the
// distributed split of Alg. 5.3 through the Negotiator), orders its own open tasks by travel
// cost ("the slaves perform the tasks in an order taking into account the navigation cost"),
// plans on the received grid with the distance transform (eq. 4.1), drives there with the
// navigation::NavigationSupervisor (yielding to higher-priority robots, replanning around
// them, backing off), faces the task's heading or a known landmark (scan_heading.h), requests
// the RoSi scan, and acknowledges the task to its master (position ID 1).
//
// Robustness (ours; the thesis has no rule for an unreachable place): a failed task (no path,
// navigation timeout, scan failure) stays this slave's and is tried again after the other
// tasks, once a new grid arrived or retry_interval passed, with a goal search radius growing
// with the attempt, up to max_task_attempts; then it is handed to a live peer
// (Negotiator::handBack) or, with none, reported FAILED to the master. A task handed back to
// this slave after it gave it up is final (FAILED). A peer declared down for down_grace has its
// open tasks taken over (Negotiator::peerDown); when this slave's own master stays down, its
// results go to the surviving master (3.2).
//
// The node feeds inputs as method calls and carries the outputs of takeOutbox() out: velocity
// commands, negotiation messages, acknowledgements, scan requests (answered with
// scanRequestResult), planned paths and log lines.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/allocation/negotiation.h"
#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/navigation/navigation_supervisor.h"
#include "coop_mapping/navigation/obstacle_memory.h"

namespace coop_mapping {
namespace allocation {

struct ExecutorParams {
  std::string self = "slave1";
  std::string master = "master1";
  std::vector<std::string> team;             ///< slaves of this master (priority = order); has self
  std::vector<std::string> masters;          ///< robots that always have priority (masters)
  std::string variant_name = "distributed";  ///< for the log (the strategy is in negotiation)
  double grid_wait = 3.0;                    ///< s to wait for the OG map after the task list
  double peer_wait = 1.0;      ///< s to wait for the peers' positions before allocating
  double scan_duration = 0.0;  ///< requested RoSi scan duration (0 = RoSi default)
  double scan_timeout = 60.0;  ///< s to wait for a scan result (then scan again)
  double goal_search = 1.0;    ///< m around a place to find a reachable cell (x attempt)
  /// Blocked (a robot or an obstacle ahead, no progress) this close to the place (m): scan from
  /// where it stands; RoSi sees 8 m (a master parked on its last task place, a dead robot).
  double scan_if_blocked_within = 2.0;
  double robot_avoid_radius = 0.7;  ///< m blocked around other robots when replanning
  /// Beyond the thesis: a replan around what blocks the slave (a robot, an obstacle ahead, no
  /// progress) also treats its laser returns within this range (m) as obstacles -- a slave of
  /// the other team (whose position it is not sent), a dead robot, clutter the master's grid
  /// does not hold -- so the new path goes round them, not through them again. 0: off.
  double replan_laser_range = 0.0;
  /// m a path point may move sideways off the walls (exploration::centrePath(); the path is
  /// then the dense cell path, not its turning points); 0: off
  double path_centre_shift = 0.0;
  /// Beyond the thesis (keep right): a replan around what blocks the slave that finds no path
  /// while something stands within 1.2 m ahead (two slaves head-on in a corridor, each
  /// blocking the other's way) shifts the next 3 m of the old path this far to the right
  /// (less where the grid has no room), then rejoins it. Both slaves keep right, so they pass.
  /// 0: off (the old path is kept).
  double pass_offset = 0.0;
  /// s the follower keeps the laser returns within 1.2 m (ObstacleMemory; 0: the latest only)
  double obstacle_memory = 0.0;
  double down_grace = 5.0;          ///< wall s a peer must stay down before its tasks are taken
  double position_period = 1.0;     ///< s between position messages (5 x = stale)
  bool face_landmark = true;        ///< turn to a known landmark before scanning
  double face_timeout = 15.0;       ///< s at most spent turning
  bool face_task_heading = false;   ///< turn to the task's heading before scanning
  int max_task_attempts = 3;        ///< failed attempts before a hand-back / FAILED report
  double retry_interval = 30.0;     ///< s before a failed task is retried without a new grid
  int max_scan_attempts = 3;        ///< accepted scans per attempt at a place
  double scan_refused_retry = 2.0;  ///< s between requests the scanner refused
  exploration::TraversabilityParams traversability;
  /// The slave's navigation parameter set (budget = the task timeout).
  navigation::SupervisorParams nav;
  NegotiationParams negotiation;  ///< alloc.cost is set by the executor (grid travel cost)
};

/// @brief The first invalid value of `p` as one line naming the node parameter
/// ("~task_timeout ..."), nullopt when every value is valid.
/// The slave_agent node's defaults where they differ from ExecutorParams' (slave_agent and
/// coop_sim start from these before reading slave_agent.yaml).
ExecutorParams slaveAgentDefaults();
/// The executor's numeric parameters by their yaml / ROS names (slave_agent.yaml), with the
/// follower's (exploration::readFollowerParams); `get(key, &value)` leaves the value unchanged
/// when the key is absent. One list for slave_agent and coop_sim's robot configuration.
void readExecutorParams(const std::function<void(const char* key, double* value)>& get,
                        ExecutorParams* params);
std::optional<std::string> checkParams(const ExecutorParams& p);

/// A task of the master's list without ROS types.
struct ExecTask {
  enum class State : uint8_t { OPEN, DONE, FAILED };
  uint32_t id = 0;
  Point2 place;
  double heading = std::numeric_limits<double>::quiet_NaN();  ///< NaN: none
  uint32_t group = 0;
  double detection_time = 0.0;
  std::string assigned_slave;  ///< centralized list: the slave the master chose; "" otherwise
  std::string master;          ///< the task's owner ("" = this slave's master)
  State state = State::OPEN;
};

struct ExecLog {
  enum class Level : uint8_t { DEBUG, INFO, WARN, ERROR };
  Level level = Level::INFO;
  std::string text;
};

/// Acknowledgement to a master (position ID 1): the task's outcome.
struct ExecAck {
  uint32_t task = 0;
  bool done = true;  ///< false: FAILED
  Point2 position;   ///< the place acknowledged
  std::string to;
};

struct ScanRequest {
  uint32_t task = 0;
  double duration = 0.0;
};

struct Velocity {
  double linear = 0.0;
  double angular = 0.0;
};

struct ExecOutbox {
  std::vector<Velocity> cmds;
  std::vector<AllocationMessage> messages;
  std::vector<ExecAck> acks;
  std::vector<ScanRequest> scans;                        ///< answer with scanRequestResult
  std::vector<std::vector<exploration::Point2D>> plans;  ///< paths planned (world frame)
  std::vector<ExecLog> logs;
  /// The master results go to changed (relay to the survivor, or back to the own master):
  /// the node sends the recent scans again to it.
  std::optional<std::string> relay;
  bool empty() const {
    return cmds.empty() && messages.empty() && acks.empty() && scans.empty() && plans.empty() &&
           logs.empty() && !relay;
  }
};

enum class ExecState : uint8_t { IDLE, NAVIGATING, SCANNING, DONE };
const char* execStateName(ExecState s);

struct ExecStatus {
  ExecState state = ExecState::IDLE;
  uint32_t current_task = 0;  ///< 0 = none
  uint32_t tasks_done = 0;
  uint32_t tasks_total = 0;
  std::string detail;  ///< "state[: detail]; handed over N, received M, retries K"
};

struct Liveness {
  std::string robot;
  bool up = false;
};

class SlaveTaskExecutor {
 public:
  explicit SlaveTaskExecutor(ExecutorParams params);
  ~SlaveTaskExecutor();

  // ---- inputs ----
  /// @brief The master's command (Fig. 5.3): its task list. Tasks with a non-finite place are
  /// dropped (warning), finished ones skipped; the list is allocated on a later tick().
  void command(const std::string& source, const std::vector<ExecTask>& tasks, double now);
  /// @brief A new occupancy grid from the master (a map update: failed tasks become due).
  void setGrid(exploration::OccupancyGrid grid);
  /// @brief Another robot's actual position (position ID 0); non-finite ones are ignored.
  void robotPosition(const std::string& robot, const Point2& p, double now);
  /// @brief A negotiation message from a peer.
  void negotiation(const AllocationMessage& m, double now);
  /// @brief The coordinator's liveness report.
  void teamStatus(const std::vector<Liveness>& robots, double now, double wall_now);
  /// @brief Known landmarks of the master's feature map (floor plane, for facing one).
  void setLandmarks(std::vector<Point2> landmarks) { landmarks_ = std::move(landmarks); }
  /// @brief One control step. `pose`: nullopt when unknown; a non-finite one is rejected
  /// with an error (nothing else changes). `obstacles`: laser end points, robot frame.
  void tick(double now, const std::optional<exploration::Pose2D>& pose,
            const std::vector<exploration::Point2D>& obstacles);
  /// @brief The answer to a ScanRequest of the outbox.
  void scanRequestResult(double now, bool accepted, uint32_t scan_id, const std::string& message);
  /// @brief rosi_capture's status of a scan (a partial / failed scan comes only here).
  void scanStatus(double now, uint32_t task, uint32_t scan_id, bool complete,
                  const std::string& message);
  /// @brief A scan result arrived. False (with a warning) when it is not the one expected
  /// (unknown task, not scanning, a second result): the node drops it. True: the node sends
  /// it once it has its scanning pose and then calls scanSent().
  bool scanResult(uint32_t task, double now);
  /// @brief The scan accepted by scanResult() was sent to masterNow(): the task is done.
  void scanSent(double now);
  /// @brief True while a scan accepted by scanResult() waits for scanSent().
  bool awaitingScanSend() const { return scan_received_; }
  /// @brief This slave's own position (sent with its messages).
  void setPosition(const exploration::Pose2D& pose);

  // ---- outputs ----
  ExecOutbox takeOutbox();
  ExecStatus status() const;
  /// @brief The master results go to now (the survivor once the own master is down).
  std::string masterNow() const { return relay_master_.empty() ? p_.master : relay_master_; }
  /// @brief The master owning a task (its own field, else this slave's master).
  std::string taskMaster(uint32_t id) const;
  /// @brief Who gets this slave's actual position: the team's live peers and masterNow().
  std::vector<std::string> positionRecipients() const;
  /// @brief Path travel cost on the grid (Euclidean without one; infinite if unreachable).
  double travelCost(const Point2& a, const Point2& b);
  const Negotiator& negotiator() const { return *negotiator_; }
  ExecState state() const { return state_; }
  std::optional<uint32_t> current() const { return current_; }
  bool hasGrid() const { return grid_.has_value(); }

 private:
  struct Retry {
    int attempts = 0;       ///< failed attempts so far
    double failed_at = 0;   ///< time of the last failure
    uint64_t grid_seq = 0;  ///< grid_seq_ at the last failure
    std::string why;
  };

  void log(ExecLog::Level level, const std::string& text);
  void stop() { out_.cmds.push_back({}); }
  void flushNegotiator(double now);
  void maybeStartCommand(double now, const std::optional<exploration::Pose2D>& pose);
  void peerLiveness(const std::vector<Liveness>& robots, double now, double wall_now);
  void masterLiveness(const std::vector<Liveness>& robots, double wall_now);
  void checkHandover(double now);
  void startNextTask(const exploration::Pose2D& pose, double now);
  /// Own open tasks to do now (fresh, else due retries); *waiting: a failed one not yet due.
  std::vector<uint32_t> tasksToDo(double now, std::optional<uint32_t>* waiting);
  void navigate(const exploration::Pose2D& pose, const std::vector<exploration::Point2D>& obstacles,
                double now);
  void scanning(double now);
  std::optional<std::vector<exploration::Point2D>> plan(const exploration::Pose2D& pose,
                                                        bool avoid_robots);
  bool turnToFace(const exploration::Pose2D& pose, double now);
  void chooseFaceHeading(const exploration::Pose2D& pose, double now);
  void startScan(double now);
  void finishTask(bool success, const std::string& why, double now);
  void taskFailed(uint32_t id, const std::string& why, double now);
  void giveUp(uint32_t id, const std::string& why, double now);
  const exploration::DistanceTransform* transformFrom(const exploration::Cell& c);
  /// every other robot whose position is fresh (world frame)
  std::vector<exploration::Point2D> knownRobots(double now) const;
  std::vector<exploration::Point2D> higherPriorityRobots(double now) const;
  std::optional<std::vector<exploration::Point2D>> passOnTheRight(
      const exploration::Pose2D& pose, const std::vector<uint8_t>& grid_blocked);
  int priorityOf(const std::string& robot) const;
  bool inTeam(const std::string& robot) const;

  ExecutorParams p_;
  std::unique_ptr<Negotiator> negotiator_;
  navigation::NavigationSupervisor nav_;
  navigation::ObstacleMemory obstacle_memory_;     // the last seconds' laser returns (follower)
  std::vector<exploration::Point2D> laser_world_;  // the latest returns (world), replan_laser_range
  ExecOutbox out_;

  // Maps and planning.
  std::optional<exploration::OccupancyGrid> grid_;
  std::map<int, exploration::DistanceTransform> dt_cache_;
  uint64_t grid_seq_ = 0;  ///< grids received so far (a map update)
  std::vector<Point2> landmarks_;

  // Command, team and liveness.
  std::vector<ExecTask> pending_command_;
  double command_time_ = 0.0;
  bool command_pending_ = false;
  std::map<uint32_t, ExecTask> tasks_;
  std::map<std::string, Point2> robot_positions_;
  std::map<std::string, double> robot_seen_;
  std::map<std::string, double> down_since_;  ///< wall s
  std::string relay_master_;
  bool master_seen_up_ = false;
  std::optional<double> master_down_since_;  ///< wall s
  double last_no_pose_warn_ = -1e300;
  double last_bad_pose_error_ = -1e300;

  // Execution.
  ExecState state_ = ExecState::IDLE;
  std::optional<uint32_t> current_;
  Point2 goal_;
  double goal_radius_ = 1.0;  ///< m around goal_ searched for a reachable cell (this attempt)
  double task_start_ = 0.0;
  bool faced_ = false;
  bool scan_here_ = false;  ///< blocked near the place: scan from the current position
  std::optional<double> face_heading_;
  std::optional<double> face_start_;  ///< task_start_ of the place the heading was chosen for
  double face_turn_start_ = 0.0;
  int scan_attempts_ = 0;
  uint32_t scan_id_ = 0;
  double scan_start_ = 0.0;
  double scan_retry_at_ = -1e300;
  std::optional<double> scan_first_try_;
  bool scan_request_out_ = false;
  bool scan_received_ = false;
  uint32_t tasks_done_ = 0;
  uint32_t handovers_ = 0;
  std::optional<double> last_handover_check_;
  std::set<uint32_t> handed_to_me_;
  std::map<uint32_t, Retry> retries_;
  uint32_t retries_started_ = 0;
  std::set<uint32_t> given_up_;
  std::vector<uint32_t> failed_;
  std::string detail_;
};

}  // namespace allocation
}  // namespace coop_mapping
