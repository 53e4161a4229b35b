// Plain 2D occupancy grid (nav_msgs/OccupancyGrid semantics without ROS), the merge of the
// masters' grids into one global grid, and map_server PGM + YAML I/O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace coop_mapping {
namespace fusion {

/// Row-major int8 grid: -1 unknown, 0 free .. 100 occupied; cell (0,0) at origin (x, y),
/// rows along +y (as nav_msgs/OccupancyGrid; origin yaw must be 0).
struct OccupancyGrid2D {
  double resolution = 0.1;
  double origin_x = 0.0, origin_y = 0.0;
  uint32_t width = 0, height = 0;
  std::vector<int8_t> data;

  bool valid() const;
  int8_t at(uint32_t col, uint32_t row) const {
    return data[static_cast<size_t>(row) * width + col];
  }
  /// @brief Value of the cell holding world point (x, y); -1 outside the grid.
  int8_t valueAt(double x, double y) const;
};

/// @brief Max-evidence combination of two cell values: unknown (-1) loses to any known value;
/// otherwise the value farther from 50 wins, ties go to the more occupied one.
int8_t maxEvidence(int8_t a, int8_t b);

/// @brief Fuses grids into one covering the union of their extents at the finest input
/// resolution; each cell takes the max-evidence value of the input cells under its centre.
/// Invalid grids are skipped; returns an empty grid when none is valid.
OccupancyGrid2D mergeGrids(const std::vector<OccupancyGrid2D>& grids);

/// Thresholds of map_server's trinary mode.
struct MapServerThresholds {
  double occupied = 0.65;
  double free = 0.196;
};

/// @brief Writes map_server files: `<pgm_path>` (occupied 0, free 254, unknown 205, as
/// map_saver does) and `<yaml_path>` (image, resolution, origin, negate, thresholds).
bool saveMapServer(const OccupancyGrid2D& grid, const std::string& pgm_path,
                   const std::string& yaml_path, std::string* error,
                   const MapServerThresholds& thresholds = {});

/// @brief Reads a map_server YAML + image (PGM/PNG, negate and thresholds honoured) into a
/// grid with 100 occupied, 0 free, -1 unknown.
bool loadMapServer(const std::string& yaml_path, OccupancyGrid2D* grid, std::string* error);

}  // namespace fusion
}  // namespace coop_mapping
