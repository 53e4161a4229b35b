// One step of the general approach (thesis 4.3.1, Fig. 4.6) without ROS.
#include "coop_mapping/exploration/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coop_mapping/exploration/path_centring.h"

namespace coop_mapping {
namespace exploration {

ExplorationPlanner::ExplorationPlanner(const PlannerParams& params,
                                       std::unique_ptr<MasterStrategy> strategy)
    : params_(params), strategy_(std::move(strategy)) {
  if (!strategy_) strategy_ = std::make_unique<FrontierStrategy>(StrategyParams{});
}

PlanResult ExplorationPlanner::plan(const OccupancyGrid& grid, StrategyInput input) {
  PlanResult res;
  last_grid_ = &grid;
  last_heading_ = input.pose.theta;
  const Cell start = grid.worldToCell(Point2D{input.pose.x, input.pose.y});
  std::vector<size_t> no_go;  // the cells of the places the robot could not pass
  for (const auto& g : no_go_) {
    const Cell c = grid.worldToCell(g.first);
    const int r = static_cast<int>(std::ceil(g.second / grid.resolution()));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if ((dx * dx + dy * dy) * grid.resolution() * grid.resolution() <= g.second * g.second &&
            grid.inBounds(c.x + dx, c.y + dy) && !(c.x + dx == start.x && c.y + dy == start.y))
          no_go.push_back(grid.index(c.x + dx, c.y + dy));
  }
  dt_.compute(grid, params_.traversability, {start},
              no_go.empty() ? nullptr : &no_go);              // eq. 4.1, once for all
  res.regions = findFrontierRegions(grid, params_.frontier);  // Fig. 4.2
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
  res.decision = strategy_->decide(input);  // eq. 4.2-4.7 under 5.4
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
  if (params_.centre_shift > 0.0) {
    PathCentringParams cp;
    cp.max_shift = params_.centre_shift;
    cp.comfort = params_.traversability.comfort_clearance;
    centrePath(*last_grid_, cp, &res->path);
  }
  res->path_length_m = pathLength(cells) * last_grid_->resolution();
  return true;
}

bool ExplorationPlanner::nextBest(PlanResult* result) const {
  if (!result) return false;
  const auto& ranking = result->decision.selection.ranking;
  size_t k = 0;
  while (k < ranking.size() && ranking[k] != result->region) ++k;
  for (++k; k < ranking.size(); ++k)
    if (!isBlacklisted(result->regions[ranking[k]].target_world) &&
        buildPath(result, ranking[k], last_heading_))
      return true;
  result->region = -1;
  return false;
}

void ExplorationPlanner::reportFailure(const Point2D& target) {
  for (auto& f : failures_) {
    if (distance(f.first, target) <= params_.blacklist_radius) {
      if (++f.second >= params_.max_failures && !isBlacklisted(target))
        blacklist_.push_back(f.first);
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

FrontierLeft frontierLeft(const PlanResult& plan, const ExplorationPlanner& planner, size_t keep) {
  FrontierLeft left;
  std::vector<const FrontierRegion*> kept;
  for (const auto& r : plan.regions) {
    if (!r.reachable) {
      ++left.unreachable_regions;
      left.unreachable_m += r.extent;
    } else if (planner.isBlacklisted(r.target_world)) {
      ++left.blacklisted_regions;
      left.blacklisted_m += r.extent;
    } else {
      continue;
    }
    kept.push_back(&r);
  }
  std::stable_sort(kept.begin(), kept.end(), [](const FrontierRegion* a, const FrontierRegion* b) {
    return a->extent > b->extent;
  });
  for (size_t i = 0; i < kept.size() && i < keep; ++i) left.largest.push_back(*kept[i]);
  return left;
}

std::string FrontierLeft::describe() const {
  char buf[256];
  std::string out;
  if (unreachable_regions == 0 && blacklisted_regions == 0) return "no frontier left";
  std::snprintf(buf, sizeof(buf), "%d frontier regions (%.1f m) unreachable", unreachable_regions,
                unreachable_m);
  out = buf;
  if (blacklisted_regions > 0) {
    std::snprintf(buf, sizeof(buf), ", %d (%.1f m) given up after failures", blacklisted_regions,
                  blacklisted_m);
    out += buf;
  }
  if (!largest.empty()) {
    out += "; largest:";
    for (size_t i = 0; i < largest.size(); ++i) {
      std::snprintf(buf, sizeof(buf), "%s %.1f m at (%.1f, %.1f)", i ? "," : "", largest[i].extent,
                    largest[i].target_world.x, largest[i].target_world.y);
      out += buf;
    }
  }
  return out;
}

}  // namespace exploration
}  // namespace coop_mapping
