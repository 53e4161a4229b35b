// Edge maps (thesis 5.2.1, map ID 0 of Table 5.1), ROS-free: "The map is represented in the
// form of edges to save bandwidth cost of communication. When this map is received, the robot
// needs to perform a simple reconstruction of the occupancy map based on these edges as well as
// on the scanning position from which the edges were determined."
//
// Extraction casts rays from the scanning position through the sender's occupancy grid; the
// first occupied cell of a ray is an obstacle edge point, a ray that ends in free space (sensor
// range, unknown space, map border) leaves a free ray end. Reconstruction casts the same
// (Bresenham) rays from the scanning position: cells before an end are free, obstacle ends are
// occupied. Only what the sender saw from the scanning position travels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace coop_mapping {
namespace protocol {

/// A plain occupancy grid (nav_msgs/OccupancyGrid layout without ROS): row-major, cell (0,0) at
/// the origin corner, values -1 unknown, 0..100 occupancy probability. Origin yaw is 0.
struct GridMap {
  int width = 0;
  int height = 0;
  double resolution = 0.05;
  double origin_x = 0.0;
  double origin_y = 0.0;
  std::vector<int8_t> cells;

  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  int8_t at(int x, int y) const { return cells[static_cast<size_t>(y) * width + x]; }
  int8_t& at(int x, int y) { return cells[static_cast<size_t>(y) * width + x]; }
  /// @brief Cell containing a point (may be outside the grid).
  std::pair<int, int> cellOf(double x, double y) const;
  /// @brief Centre of a cell in map coordinates.
  std::pair<double, double> centre(int x, int y) const;
};

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// The content of coop_mapping/EdgeMap: obstacle edges, free ray ends, scanning position.
struct EdgeMapData {
  double resolution = 0.05;
  double scan_x = 0.0;
  double scan_y = 0.0;
  double scan_theta = 0.0;
  double sensor_range = 8.0;
  std::vector<Point2> obstacles;
  std::vector<Point2> free_ends;
};

struct EdgeMapOptions {
  int occupied_threshold = 65;  ///< cells >= this are obstacles
  int free_threshold = 25;      ///< cells in [0, this] are free; others stop a ray as unknown
  double sensor_range = 8.0;    ///< SICK LMS200 range used by the masters (m)
};

/// @brief Bresenham cells from (x0,y0) to (x1,y1), both included.
std::vector<std::pair<int, int>> bresenham(int x0, int y0, int x1, int y1);

/// @brief Edge map of `grid` as seen from the scanning position (thesis 5.2.1).
EdgeMapData extractEdgeMap(const GridMap& grid, double scan_x, double scan_y, double scan_theta,
                           const EdgeMapOptions& options = {});

/// @brief Reconstruction by ray casting from the scanning position into `grid` (its geometry
/// is kept; cells on a ray become free (0), obstacle ends occupied (100); others untouched).
/// @return number of cells written.
size_t reconstructEdgeMap(const EdgeMapData& edges, GridMap* grid);

/// @brief Bytes of the edge map as coop_mapping/EdgeMap on the wire (ROS serialization).
size_t edgeMapWireBytes(const EdgeMapData& edges, size_t frame_id_length = 3);
/// @brief Bytes of the grid as nav_msgs/OccupancyGrid on the wire (ROS serialization).
size_t gridWireBytes(const GridMap& grid, size_t frame_id_length = 3);

}  // namespace protocol
}  // namespace coop_mapping
