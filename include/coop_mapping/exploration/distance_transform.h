// Navigation cost by the distance transform of thesis 4.2.2 (Latombe's navigation function,
// Zelinsky's distance transform):
//   eq. 4.1  E_{x,y} = 0 at the robot cell, infinity elsewhere; the wave then lowers every
//            cell to min(neighbour + step), step 1 laterally and sqrt(2) diagonally, and stops
//            at obstacles (inflated by the robot radius so the robot fits).
//   eq. 4.2  E^d_{F_i} = E_{x,y} at the (snapped) centroid of frontier region F_i.
// One transform from the robot gives the cost of every frontier at once. A path is found by
// steepest descent from the goal; on ties the step that keeps the current direction wins, which
// minimises turns (4.2.2). Several seeds give the multi-robot / multi-goal transform the slaves
// use (4.3.3).
//
// Not OpenCV's cv::distanceTransform: that computes the distance to the nearest zero pixel in
// an obstacle-free image and cannot treat obstacles as barriers (a geodesic transform), so the
// wave is hand-written as an exact bucketed Dijkstra (Dial's algorithm: every step costs >= 1,
// so unit-wide buckets pop cells in final order) — the same values as the thesis' repeated
// raster scans, in one pass. Obstacle inflation does use OpenCV (cv::dilate).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

/// How a grid becomes a traversability mask (and cell costs) for the wave.
/// Beyond the thesis' dilation by the robot radius (4.2.2): a cell is blocked when the Euclidean
/// distance from its centre to the nearest Occupied cell centre is below robot_radius minus a
/// tolerance of half a cell (a hit cell's centre lies up to half a cell from the surface the
/// laser saw, so a doorway 2 x 5 cm wider than the body stays open at 0.1 m cells). Cells with
/// less than comfort_clearance pay up to clearance_cost extra per step, so paths keep to the
/// middle of corridors and doorways where there is room (a costmap's inflation cost).
struct TraversabilityParams {
  double robot_radius = 0.30;         ///< the body's radius (metres)
  double clearance_tolerance = -1.0;  ///< metres subtracted from robot_radius; < 0: half a cell
  double comfort_clearance = 0.0;     ///< metres of clearance below which steps cost more (0: off)
  double clearance_cost = 0.0;  ///< extra step cost (x the step) at the hard limit, 0 at comfort
  bool unknown_traversable = false;  ///< let the wave cross unknown cells (slaves with a prior map)
  /// Inflated-but-free cells within this radius of the start are released so a robot that
  /// stands close to a wall can still leave (metres; < 0: robot_radius).
  double start_release_radius = -1.0;
  /// The robot's own body around each seed is no obstacle (releaseFootprint(); metres; 0: off).
  double footprint_radius = 0.0;
  /// The hard clearance: blocked below this many metres from an Occupied cell centre.
  double hardClearance(double resolution) const {
    return robot_radius - (clearance_tolerance >= 0.0 ? clearance_tolerance : 0.5 * resolution);
  }
};

/// @brief Blocked mask (1 = the wave may not enter) from a grid: cells closer than
/// hardClearance() to an Occupied cell (cv::distanceTransform, exact L2), plus Unknown cells
/// unless unknown_traversable.
std::vector<uint8_t> traversabilityMask(const OccupancyGrid& grid,
                                        const TraversabilityParams& params);
/// @brief Same mask, and per-cell step weights (>= 1; empty when clearance_cost is 0).
std::vector<uint8_t> traversabilityMask(const OccupancyGrid& grid,
                                        const TraversabilityParams& params,
                                        std::vector<float>* weights);

/// @brief Distance (cells) from every cell centre to the nearest Occupied cell centre
/// (cv::distanceTransform, exact L2; +inf everywhere when nothing is Occupied), row-major.
std::vector<float> occupiedClearance(const OccupancyGrid& grid);

/// @brief Offsets (x, y) within hardClearance() of a cell (the cells whose Occupied state blocks
/// it).
std::vector<Cell> inflationOffsets(const OccupancyGrid& grid, const TraversabilityParams& params);
/// @brief True when an Occupied cell lies at `c` + one of `offsets` (inflationOffsets()): at a
/// known cell the same answer as traversabilityMask(), in O(offsets) instead of a whole-grid
/// transform (master_explorer checks its path ahead with it every second).
bool inflatedObstacleAt(const OccupancyGrid& grid, const std::vector<Cell>& offsets, const Cell& c);

/// @brief Releases inflated cells around `start` (not the Occupied ones themselves), see
/// TraversabilityParams::start_release_radius.
void releaseAround(const OccupancyGrid& grid, const Cell& start, double radius_m,
                   std::vector<uint8_t>* blocked);

/// @brief The robot's own body is no obstacle for it (costmap_2d clears the footprint the
/// same way): Occupied and Unknown cells within `body_radius_m` of `start` are released, and
/// the blocking they caused around them is recomputed from the Occupied cells that remain.
/// Another robot's laser sees the body and the shared grid keeps it; without this the robot
/// stands in an island of inflation it can never leave. Cells farther than body_radius_m +
/// hardClearance() are untouched; use a radius no larger than the body (+ a cell).
void releaseFootprint(const OccupancyGrid& grid, const Cell& start, double body_radius_m,
                      const TraversabilityParams& params, std::vector<uint8_t>* blocked);

class DistanceTransform {
 public:
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();

  /// @brief Runs the wave (eq. 4.1) over a width x height mask from the seed cells (value 0).
  /// Seeds outside the grid are ignored; a blocked seed still starts the wave.
  /// `weights` (optional, width x height, each >= 1): a step into a cell costs its length times
  /// the cell's weight.
  void compute(int width, int height, const std::vector<uint8_t>& blocked,
               const std::vector<Cell>& seeds, const std::vector<float>* weights = nullptr);
  /// @brief Convenience: mask from the grid (with release around the first seed) + compute.
  /// `extra_blocked` (optional, row-major cell indices): blocked as well, before the release.
  void compute(const OccupancyGrid& grid, const TraversabilityParams& params,
               const std::vector<Cell>& seeds, const std::vector<size_t>* extra_blocked = nullptr);

  int width() const { return width_; }
  int height() const { return height_; }
  bool inBounds(const Cell& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  /// @brief Transform value in cell units (lateral step 1), kInfinity when unreachable.
  float value(const Cell& c) const;
  bool reachable(const Cell& c) const { return inBounds(c) && value(c) < kInfinity; }
  /// @brief E^d of eq. 4.2 in metres: value(c) * resolution.
  double cost(const Cell& c, double resolution) const { return value(c) * resolution; }

  /// @brief Steepest descent from `from` down to a seed (4.2.2). Each step goes to the
  /// neighbour with the largest drop per step length (1 on a shortest path); among steps within
  /// `tie_tolerance` of the steepest the one closest to the current direction wins (initially
  /// `heading`, radians, world frame; afterwards the previous step), so straight runs are kept
  /// and turns minimised. Returns cells from `from` to the seed; empty if unreachable.
  std::vector<Cell> descend(const Cell& from, double heading, float tie_tolerance = 1e-4f) const;
  /// @brief Path from the seed to `goal` (reverse of descend(goal, ...), the previous-step
  /// rule keeping straight runs). Empty if unreachable.
  std::vector<Cell> pathTo(const Cell& goal, double heading_at_goal = 0.0) const;

  const std::vector<float>& values() const { return value_; }  ///< padded layout, see index()

 private:
  int pad(int x, int y) const { return (y + 1) * stride_ + (x + 1); }
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::vector<float> value_;  // padded by one cell on every side (border = infinity, blocked)
};

/// @brief Converts a cell path to world points (cell centres).
std::vector<Point2D> cellsToWorld(const OccupancyGrid& grid, const std::vector<Cell>& cells);
/// @brief Keeps only the cells where the step direction changes (plus both ends): the "turns".
std::vector<Cell> simplifyPath(const std::vector<Cell>& cells);
/// @brief Number of direction changes along a cell path.
int countTurns(const std::vector<Cell>& cells);
/// @brief Path length in cell units (1 lateral, sqrt2 diagonal).
double pathLength(const std::vector<Cell>& cells);

}  // namespace exploration
}  // namespace coop_mapping
