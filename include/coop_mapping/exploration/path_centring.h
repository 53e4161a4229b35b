// Beyond the thesis: a cell path moved off the walls by up to a cell, where it is tight.
//
// A path descended through the distance transform (4.2.2) runs through cell centres: in a
// doorway 10 cm wider than the body it may run a whole cell (10 cm) off the opening's centre
// line, which leaves the body no room at all (coop_sim --model robots: masters held at office
// doors of computer_center_60x20 for minutes, the path at x 11.95 in a door centred at 12.05).
// centrePath() moves each point with less than `comfort` clearance sideways (normal to the
// path) by at most `max_shift`, to where its distance to the nearest Occupied cell centre is
// largest: between two jambs that is the middle of the opening (to half a cell, as the
// grid knows the walls); along a single wall it is away from it.
#pragma once

#include <vector>

#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

struct PathCentringParams {
  double max_shift = 0.1;  ///< m a point may move sideways (a cell at 0.1 m)
  double comfort = 0.8;    ///< m: points with at least this clearance stay where they are
  double step = 0.01;      ///< m between the sideways offsets tried
};

/// @brief Moves the points of `path` (world frame, dense: one per cell) sideways off the walls;
/// the first and the last point stay. Returns how many points moved.
int centrePath(const OccupancyGrid& grid, const PathCentringParams& params,
               std::vector<Point2D>* path);

}  // namespace exploration
}  // namespace coop_mapping
