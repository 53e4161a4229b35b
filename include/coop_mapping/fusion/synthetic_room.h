// Structured synthetic room and a RoSi-like scanner for tests and benchmarks: walls, floor,
// ceiling and a few boxes (so registration is well conditioned), scanned by a 2D line
// scanner rotating about the sensor's z axis (lines x points = an organized range image).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/scan.h"

namespace coop_mapping {
namespace fusion {

struct SyntheticBox {
  Eigen::Vector3d min, max;
  std::array<uint8_t, 3> color;
};

/// Interior [0, size_x] x [0, size_y] x [0, height]; walls of wall_thickness outside it.
struct SyntheticRoom {
  double size_x = 8.0, size_y = 6.0, height = 2.8, wall_thickness = 0.2;
  std::vector<SyntheticBox> boxes;

  /// @brief An 8 x 6 x 2.8 m room with a pillar, a cabinet and a crate.
  static SyntheticRoom standard();
  /// @brief Floor plan: walls and box footprints 100, interior 0.
  OccupancyGrid2D floorPlan(double resolution) const;
  /// @brief Range along the ray (origin, unit dir) to the first surface; colour of the hit.
  double raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                 std::array<uint8_t, 3>* color) const;
};

struct SyntheticScanOptions {
  uint32_t lines = 200;            ///< rotation steps over 360 deg about sensor z
  uint32_t points_per_line = 240;  ///< elevation samples per line
  double min_elevation = -1.35, max_elevation = 1.35;  ///< rad
  double range_noise = 0.003;                          ///< Gaussian sigma (m)
  double max_range = 30.0;
  uint32_t seed = 1;
};

/// @brief Scans the room from sensor_pose (sensor frame -> map); points in the sensor frame,
/// organized lines x points_per_line, pose stored in the scan.
Scan syntheticScan(const SyntheticRoom& room, const Eigen::Isometry3d& sensor_pose,
                   const SyntheticScanOptions& options = {});

}  // namespace fusion
}  // namespace coop_mapping
