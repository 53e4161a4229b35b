// One step of the general approach (thesis 4.3.1, Fig. 4.6) without ROS.
#include "coop_mapping/exploration/planner.h"

#include <cmath>

namespace coop_mapping {
namespace exploration {

ExplorationPlanner::ExplorationPlanner(const PlannerParams& params, std::unique_ptr<MasterStrategy> strategy)
    : params_(params), strategy_(std::move(strategy)) {
  if (!strategy_) strategy_ = std::make_unique<FrontierStrategy>(StrategyParams{});
}

PlanResult ExplorationPlanner::plan(const OccupancyGrid& grid, StrategyInput input) {
  PlanResult res;
  last_grid_ = &grid;
  last_heading_ = input.pose.theta;
  const Cell start = grid.worldToCell(Point2D{input.pose.x, input.pose.y});
  dt_.compute(grid, params_.traversability, {start});                 // eq. 4.1, once for all
  res.regions = findFrontierRegions(grid, params_.frontier);          // Fig. 4.2
  snapTargets(grid, dt_, &res.regions);
  std::vector<uint8_t> blocked(res.regions.size(), 0);
  for (size_t i = 0; i < res.regions.size(); ++i) {
    blocked[i] = isBlacklisted(res.regions[i].target_world) ? 1 : 0;
    if (i < input.blocked_regions.size() && input.blocked_regions.size() == res.regions.size())
      blocked[i] = blocked[i] || input.blocked_regions[i];
    if (res.regions[i].reachable && !blocked[i]) ++res.reachable_regions;
  }
  input.blocked_regions = blocked;
  input.grid = &grid;
  input.dt = &dt_;
  input.regions = &res.regions;
  res.decision = strategy_->decide(input);                            // eq. 4.2-4.7 under 5.4
  for (size_t k = 0; k < res.decision.selection.ranking.size(); ++k) {
    if (buildPath(&res, res.decision.selection.ranking[k], input.pose.theta)) return res;
  }
  res.region = -1;
  res.done = res.reachable_regions == 0;
  return res;
}

bool ExplorationPlanner::buildPath(PlanResult* res, int region, double heading) const {
  if (!last_grid_ || region < 0 || region >= static_cast<int>(res->regions.size())) return false;
  const FrontierRegion& reg = res->regions[region];
  // Descend from the target; the previous-step rule keeps straight runs (4.2.2).
  std::vector<Cell> cells = dt_.pathTo(reg.target, heading + M_PI);
  if (cells.empty()) return false;
  res->region = region;
  res->target = reg.target_world;
  res->path_cells = cells;
  res->path = cellsToWorld(*last_grid_, cells);
  res->path_length_m = pathLength(cells) * last_grid_->resolution();
  return true;
}

bool ExplorationPlanner::nextBest(PlanResult* result) const {
  if (!result) return false;
  const auto& ranking = result->decision.selection.ranking;
  size_t k = 0;
  while (k < ranking.size() && ranking[k] != result->region) ++k;
  for (++k; k < ranking.size(); ++k)
    if (!isBlacklisted(result->regions[ranking[k]].target_world) && buildPath(result, ranking[k], last_heading_))
      return true;
  result->region = -1;
  return false;
}

void ExplorationPlanner::reportFailure(const Point2D& target) {
  for (auto& f : failures_) {
    if (distance(f.first, target) <= params_.blacklist_radius) {
      if (++f.second >= params_.max_failures && !isBlacklisted(target)) blacklist_.push_back(f.first);
      return;
    }
  }
  failures_.emplace_back(target, 1);
  if (params_.max_failures <= 1) blacklist_.push_back(target);
}

bool ExplorationPlanner::isBlacklisted(const Point2D& target) const {
  for (const auto& b : blacklist_)
    if (distance(b, target) <= params_.blacklist_radius) return true;
  return false;
}

}  // namespace exploration
}  // namespace coop_mapping
