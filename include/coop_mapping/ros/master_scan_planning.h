// Scan places for a master's slaves (view planning, exploration/view_planner.h) inside
// master_explorer: every `view_period` the master plans RoSi scans that cover the walls of its
// grid not yet covered by a done or planned scan of its own or of the peer master, while the
// exploration goes on (the slaves scan in parallel with the masters). The places go out in
// the task list as before (Alg. 5.2 / 5.3 share them out).
//
// Between the masters (through the coordinator, protocol 5.2): a position with ID 3
// (SCANNING) whose task list is the sender's planned tasks, done ones with STATE_DONE. The
// receiver counts their walls as covered. The thesis' masters exchange no task lists (its
// places are where each master stopped); the ID 3 position (scanning position, Table 5.2)
// carrying tasks is our choice so that the two masters never plan the same walls twice.
//
// A task of ours not yet scanned whose walls a done scan (own or the peer's) now covers (it
// would add less than half the minimum gain) is dropped from the list with one log line (the
// grid grew, or the peer scanned there). Occupied cells around the robots (their bodies) are
// not walls to plan for.
#pragma once

#include <ros/ros.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/Position.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/Task.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/view_planner.h"

namespace coop_mapping {
namespace exploration_ros {

class MasterScanPlanning {
 public:
  /// @brief Reads the view_* parameters from `pnh` (doc/exploration.md); ok() false on a bad one.
  MasterScanPlanning(ros::NodeHandle pnh, const std::string& robot);
  bool ok() const { return ok_; }
  /// ~view_planning: false = the old behaviour (a task where the master stops for a sweep).
  bool enabled() const { return enabled_; }

  /// @brief Re-plans when `view_period` has passed since the last plan: adds new tasks to
  /// `tasks` (ids from *next_id, group = `step`), drops our redundant ones. `starts`: where
  /// the slaves (and the master) are: the places must be reachable from there. `robots`: every
  /// robot's position (their bodies in the grid are not walls). True when the list changed.
  bool update(const exploration::OccupancyGrid& grid,
              const std::vector<exploration::Point2D>& starts,
              const std::vector<exploration::Point2D>& robots,
              const std::vector<exploration::Landmark2D>& landmarks, int step,
              std::vector<Task>* tasks, uint32_t* next_id);
  /// @brief A scan result relayed to us: the task (ours if its master is us or empty) is done.
  void onScanResult(const ScanResult& r);
  /// @brief The peer master's planned tasks (position ID 3).
  void onPeerTasks(const std::string& source, const Position& p);
  /// @brief The ID 3 position telling the peers our tasks (done ones marked STATE_DONE).
  Position peerMessage(const std::vector<Task>& tasks, const exploration::Pose2D& me) const;
  /// @brief True when our tasks changed since the last peerMessage() or `view_period` passed.
  bool peerMessageDue() const;
  void peerMessageSent();

  size_t doneCount() const { return done_.size(); }

 private:
  bool ok_ = false, enabled_ = true;
  std::string robot_;
  exploration::ViewPlannerParams params_;
  double period_ = 5.0;
  double robot_body_radius_ = 0.6;
  int min_step_ = 2;  ///< no plan before the master's exploration step view_min_step
  int max_total_ = 60;
  ros::Time last_plan_, last_peer_msg_;
  bool peer_dirty_ = true;
  std::set<uint32_t> done_;                        ///< our task ids with a scan result
  std::map<std::string, std::vector<Task>> peer_;  ///< the peer masters' tasks
};

}  // namespace exploration_ros
}  // namespace coop_mapping
