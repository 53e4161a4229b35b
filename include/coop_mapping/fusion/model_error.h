// Model-error evaluation of the fused 3D model (thesis 7.4, Table 7.5 "3D environmental
// model ~3.4 cm"): mean distance of fused points to the ground-truth surfaces. The truth is
// the world's floor plan (occupancy grid of the walls) extruded from floor_z to floor_z +
// wall_height, closed by a floor and a ceiling plane.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/scan.h"

namespace coop_mapping {
namespace fusion {

struct ModelErrorStats {
  size_t points = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
};

class ModelErrorEvaluator {
 public:
  /// @brief Truth from a floor plan: cells >= occupied_threshold are walls.
  ModelErrorEvaluator(const OccupancyGrid2D& truth, double wall_height, double floor_z = 0.0,
                      int occupied_threshold = 65);

  bool valid() const { return valid_; }

  /// @brief Distance of p to the nearest truth surface: min(|z - floor|, |z - ceiling|,
  /// distance to the nearest wall cell (2D point-to-square, combined with the height excess
  /// when p is outside [floor, ceiling])).
  double pointError(const Eigen::Vector3d& p) const;

  ModelErrorStats evaluate(const std::vector<ColoredPoint>& points) const;

 private:
  double wallDistance2D(double x, double y) const;
  OccupancyGrid2D truth_;
  double floor_z_, ceiling_z_;
  bool valid_ = false;
  std::vector<int> nearest_;  ///< per cell: index of the nearest wall cell (-1: none)
};

}  // namespace fusion
}  // namespace coop_mapping
