// Frontier cells and frontier regions of thesis 4.2.1 (Fig. 4.2, after Yamauchi 97):
//   (a) classify cells Open / Unknown / Occupied by the prior threshold,
//   (b) a frontier (edge) cell is an Open cell with an Unknown 4-neighbour,
//   (c) adjacent frontier cells (8-connectivity) are grouped by region growing; a region of at
//       least the robot's width is a potential destination, its centroid the target point.
// When the centroid is not itself a frontier cell of the region (curved frontiers) or cannot be
// reached, the target is snapped to the region's nearest reachable frontier cell.
#pragma once

#include <cstdint>
#include <vector>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

struct FrontierParams {
  double robot_width = 0.60;  ///< regions shorter than this are dropped (metres)
  int min_cells = 0;          ///< explicit minimum (cells); 0: ceil(robot_width / resolution)
};

struct FrontierRegion {
  int id = 0;               ///< index in the list returned by findFrontierRegions()
  std::vector<Cell> cells;  ///< the region's frontier cells
  Point2D centroid;         ///< mean of the cell centres (world)
  Cell target;              ///< snapped target cell (a frontier cell of the region)
  Point2D target_world;     ///< centre of `target`
  bool reachable = true;    ///< false when snapTargets() found no reachable cell
  double extent = 0.0;      ///< cells * resolution (metres): the region's "length"
};

/// @brief Frontier mask (1 = frontier cell): Open with an Unknown 4-neighbour (Fig. 4.2b).
std::vector<uint8_t> frontierCells(const OccupancyGrid& grid);

/// @brief True when a frontier cell (as frontierCells()) lies in the square of `radius` cells
/// around `c` (cells outside the grid skipped): O(radius^2) instead of the whole grid.
bool frontierWithin(const OccupancyGrid& grid, const Cell& c, int radius);

/// @brief Region growing over the frontier mask (8-connected), minimum size, centroid, target
/// snapped to the region cell nearest the centroid (Fig. 4.2c). Regions ordered by first cell.
std::vector<FrontierRegion> findFrontierRegions(const OccupancyGrid& grid,
                                                const FrontierParams& params);
/// @brief Same, from a precomputed mask.
std::vector<FrontierRegion> groupFrontierRegions(const OccupancyGrid& grid,
                                                 const std::vector<uint8_t>& frontier_mask,
                                                 const FrontierParams& params);

/// @brief Re-snaps every region's target to its reachable cell nearest the centroid under the
/// robot's distance transform; marks regions without any reachable cell unreachable.
void snapTargets(const OccupancyGrid& grid, const DistanceTransform& dt,
                 std::vector<FrontierRegion>* regions);

}  // namespace exploration
}  // namespace coop_mapping
