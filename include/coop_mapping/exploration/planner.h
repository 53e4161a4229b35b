// One exploration step of the general approach (thesis 4.3.1, Fig. 4.6) without ROS:
// frontier regions -> distance transform from the robot (eq. 4.1) -> snapped targets ->
// prospect values (eq. 4.2-4.5/4.7) under a master strategy (5.4) -> best target (eq. 4.6) ->
// path by steepest descent (4.2.2). Keeps the target blacklist: "If the robot is not able to
// plan or to navigate to the selected target, the next best target is chosen"; a target that
// failed twice is not offered again. Used by master_explorer and the strategy simulator.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/prospect.h"
#include "coop_mapping/exploration/strategy.h"

namespace coop_mapping {
namespace exploration {

struct PlannerParams {
  TraversabilityParams traversability;
  FrontierParams frontier;
  double blacklist_radius =
      0.6;               ///< a region whose target is this close to a blacklisted one is skipped
  int max_failures = 2;  ///< failures before a target is blacklisted
  /// m a path point may move sideways off the walls where its clearance is below
  /// traversability.comfort_clearance (centrePath(); 0: the cell centres as descended)
  double centre_shift = 0.0;
};

struct PlanResult {
  std::vector<FrontierRegion> regions;
  StrategyDecision decision;
  int region = -1;  ///< chosen region (-1: none)
  Point2D target;
  std::vector<Cell> path_cells;  ///< from the robot to the target
  std::vector<Point2D> path;     ///< the cells' centres (world frame), centred (centre_shift)
  double path_length_m = 0.0;
  /// true when no reachable, selectable region is left for this robot (Fig. 4.6 "finished")
  bool done = false;
  int reachable_regions = 0;
};

class ExplorationPlanner;

/// What is left when a robot is done: frontier it cannot reach or gave up on.
struct FrontierLeft {
  int unreachable_regions = 0;
  double unreachable_m = 0.0;   ///< frontier length (cells x resolution) of those regions
  int blacklisted_regions = 0;  ///< reachable regions whose target failed too often
  double blacklisted_m = 0.0;
  std::vector<FrontierRegion>
      largest;  ///< the largest unreachable / blacklisted ones, longest first
  /// One line for the "done" log: e.g. "3 frontier regions (4.2 m) unreachable, largest 2.1 m at
  /// (12.3, -4.0); 1 (0.9 m) given up after failures".
  std::string describe() const;
};
/// @brief Sums up the regions of a plan that are left (unreachable or blacklisted).
FrontierLeft frontierLeft(const PlanResult& plan, const ExplorationPlanner& planner,
                          size_t keep = 3);

class ExplorationPlanner {
 public:
  ExplorationPlanner(const PlannerParams& params, std::unique_ptr<MasterStrategy> strategy);

  /// @brief Runs one evaluation step for robot `input.self` at `input.pose` on `grid`.
  /// `input.grid/dt/regions` are filled in here; the rest (reservations, landmarks, time)
  /// comes from the caller.
  PlanResult plan(const OccupancyGrid& grid, StrategyInput input);
  /// @brief Next best target of a previous result after the current one failed to plan.
  /// Returns false when the ranking is exhausted.
  bool nextBest(PlanResult* result) const;

  /// @brief Records a planning / navigation failure at a target; after max_failures it is
  /// blacklisted.
  void reportFailure(const Point2D& target);
  bool isBlacklisted(const Point2D& target) const;
  const std::vector<Point2D>& blacklist() const { return blacklist_; }
  /// @brief Forgets every failure and blacklisted target (beyond the thesis: master_explorer
  /// gives the blacklisted regions another chance, a bounded number of times, before it is done).
  void forgiveFailures() {
    failures_.clear();
    blacklist_.clear();
    no_go_.clear();
  }
  /// @brief Beyond the thesis: a place the robot could not pass although the grid lets the
  /// wave through (a gap a little wider than the planner's clearance but narrower than the
  /// body's stop box): no path passes within `radius` of `p` (the robot's own cell is always
  /// released) until forgiveFailures(). Without it, every target behind such a gap was tried
  /// through it in turn, 15 s of waiting each (coop_sim on willow: hundreds of times a run).
  void addNoGo(const Point2D& p, double radius) { no_go_.emplace_back(p, radius); }
  const std::vector<std::pair<Point2D, double>>& noGo() const { return no_go_; }

  MasterStrategy& strategy() { return *strategy_; }
  const DistanceTransform& distanceTransform() const { return dt_; }
  const PlannerParams& params() const { return params_; }

 private:
  bool buildPath(PlanResult* result, int region, double heading) const;
  PlannerParams params_;
  std::unique_ptr<MasterStrategy> strategy_;
  DistanceTransform dt_;
  const OccupancyGrid* last_grid_ = nullptr;
  double last_heading_ = 0.0;
  std::vector<std::pair<Point2D, int>> failures_;
  std::vector<Point2D> blacklist_;
  std::vector<std::pair<Point2D, double>> no_go_;
};

}  // namespace exploration
}  // namespace coop_mapping
