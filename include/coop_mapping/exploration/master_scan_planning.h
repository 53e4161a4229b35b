// Scan places for a master's slaves (view planning, exploration/view_planner.h) inside the
// master's exploration loop: every `period` the master plans RoSi scans that cover the walls of
// its grid not yet covered by a done or planned scan of its own or of the peer master, while
// the exploration goes on (the slaves scan in parallel with the masters). The places go out in
// the task list (Alg. 5.2 / 5.3 share them out).
//
// Between the masters (through the coordinator, protocol 5.2): a position with ID 3
// (SCANNING) whose task list is the sender's planned tasks, done ones with state DONE. The
// receiver counts their walls as covered. The thesis' masters exchange no task lists (its
// places are where each master stopped); the ID 3 position (scanning position, Table 5.2)
// carrying tasks is our choice so that the two masters never plan the same walls twice.
//
// A task of ours not yet scanned whose walls a done scan (own or the peer's) now covers (it
// would add less than half the minimum gain) is dropped from the list with one log line (the
// grid grew, or the peer scanned there). Occupied cells around the robots (their bodies) are
// not walls to plan for. ROS-free, clock injected (`now`, seconds).
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/exploration/log_line.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/view_planner.h"

namespace coop_mapping {
namespace exploration {

/// A place to be 3D-scanned by a slave (thesis 3.2, 5.5): the ROS-free twin of
/// coop_mapping/Task (conversions in ros/exploration_conversions.h).
struct ScanTask {
  enum State : uint8_t {
    OPEN = 0,
    ASSIGNED = 1,
    RESERVED = 2,
    IN_PROGRESS = 3,
    DONE = 4,
    FAILED = 5
  };
  uint32_t id = 0;
  Pose2D place;
  uint32_t group = 0;  ///< exploration step in which the place was found (Alg. 5.3)
  double detection_time = 0.0;
  std::string master;
  std::string assigned_slave;
  uint8_t state = OPEN;
  uint32_t epoch = 0;
};

struct ScanPlanningParams {
  bool enabled = true;             ///< false: a task where the master stops for a sweep
  double period = 5.0;             ///< s between two plans (and peer messages at least)
  double robot_body_radius = 0.6;  ///< occupied cells this close to a robot are no walls
  int min_step = 2;                ///< no plan before this exploration step
  int max_total = 60;              ///< our scans at most
  /// While the master explores, a scan whose cone still looks into Unknown space (an
  /// unsettled place, view_planner.h) must add at least this many wall cells: the grid is
  /// still growing there, and a place planned for the few walls known at the exploration
  /// front sees less than one planned once they are known. Settled places and, once the
  /// master is done, every place need only view.min_new_cells. 0 = off.
  int min_new_cells_exploring = 0;
  ViewPlannerParams view;
};
/// @brief "" or what is wrong with the parameters.
std::string validateScanPlanningParams(const ScanPlanningParams& p);

class MasterScanPlanning {
 public:
  MasterScanPlanning(const ScanPlanningParams& params, const std::string& robot, LogSink log);
  bool enabled() const { return params_.enabled; }

  /// @brief Re-plans when `period` has passed since the last plan: adds new tasks to
  /// `tasks` (ids from *next_id, group = `step`), drops our redundant ones. `starts`: where
  /// the slaves (and the master) are: the places must be reachable from there. `robots`: every
  /// robot's position (their bodies in the grid are not walls). `exploring`: the master is not
  /// done yet (min_new_cells_exploring applies). True when the list changed.
  bool update(const OccupancyGrid& grid, const std::vector<Point2D>& starts,
              const std::vector<Point2D>& robots, const std::vector<Landmark2D>& landmarks,
              int step, double now, std::vector<ScanTask>* tasks, uint32_t* next_id,
              bool exploring = false);
  /// @brief A scan result relayed to us: the task (ours if its master is us or empty) is done.
  void onScanResult(const std::string& master, uint32_t task_id);
  /// @brief The peer master's planned tasks (position ID 3); non-finite places are dropped.
  void onPeerTasks(const std::string& source, const std::vector<ScanTask>& tasks);
  /// @brief Our tasks as the peers get them (done ones marked DONE).
  std::vector<ScanTask> peerMessage(const std::vector<ScanTask>& tasks) const;
  /// @brief True when our tasks changed since the last peer message or `period` passed.
  bool peerMessageDue(double now) const;
  void peerMessageSent(double now);

  size_t doneCount() const { return done_.size(); }

 private:
  void log(LogLevel level, const std::string& text, double throttle = 0.0, const char* key = "");
  ScanPlanningParams params_;
  std::string robot_;
  LogSink log_;
  bool planned_ = false, peer_sent_ = false;
  double last_plan_ = 0.0, last_peer_msg_ = 0.0;
  bool peer_dirty_ = true;
  std::set<uint32_t> done_;                            ///< our task ids with a scan result
  std::map<std::string, std::vector<ScanTask>> peer_;  ///< the peer masters' tasks
};

}  // namespace exploration
}  // namespace coop_mapping
