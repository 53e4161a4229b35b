// Shared by the slave_agent rostest nodes that play the master: the world's floor plan as the
// master's occupancy grid (OG map, map ID 1) in the map frame.
#pragma once

#include <nav_msgs/OccupancyGrid.h>

#include <algorithm>
#include <cmath>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace allocation_test {

/// @brief Occupancy grid of the world's floor plan in the map frame (master1's start at
/// world (map_x, map_y), no rotation), at about `res` metres (a multiple of the plan's).
inline nav_msgs::OccupancyGrid worldGrid(const sim::World& w, double map_x, double map_y,
                                         double res) {
  const auto& plan = w.plan();
  const int f = std::max(1, static_cast<int>(std::lround(res / plan.resolution)));
  nav_msgs::OccupancyGrid g;
  g.header.frame_id = "map";
  g.info.resolution = static_cast<float>(plan.resolution * f);
  g.info.width = static_cast<uint32_t>(plan.width / f);
  g.info.height = static_cast<uint32_t>(plan.height / f);
  g.info.origin.position.x = plan.origin.x() - map_x;
  g.info.origin.position.y = plan.origin.y() - map_y;
  g.info.origin.orientation.w = 1.0;
  g.data.assign(static_cast<size_t>(g.info.width) * g.info.height, 0);
  for (int y = 0; y < static_cast<int>(g.info.height); ++y)
    for (int x = 0; x < static_cast<int>(g.info.width); ++x) {
      bool solid = false;
      for (int dy = 0; dy < f && !solid; ++dy)
        for (int dx = 0; dx < f && !solid; ++dx)
          solid = plan.solid.at<uint8_t>(y * f + dy, x * f + dx) != 0;
      g.data[static_cast<size_t>(y) * g.info.width + x] = solid ? 100 : 0;
    }
  return g;
}

}  // namespace allocation_test
}  // namespace coop_mapping
