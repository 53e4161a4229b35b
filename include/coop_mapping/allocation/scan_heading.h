// Where a slave faces before its RoSi scan (thesis 3.5.2, 6.5.2): the slave localizes by
// matching the geometric features of its range image with the master's feature map, and the
// RoSi sees a cone of 100 deg about its forward axis, 2-8 m away (Alg. 6.4 window). The thesis
// says the slave "needs some pre-processing and coordination before it starts the process of
// feature extraction" without saying which; we turn the slave on the spot to face the nearest
// known landmark in that window that is in line of sight, unless one is already in the cone.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "coop_mapping/allocation/allocation.h"

namespace coop_mapping {
namespace allocation {

struct ScanHeadingParams {
  double min_range = 2.5;  ///< m (Alg. 6.4 accepts 2-8 m; margins for the pose error)
  double max_range = 7.0;  ///< m
  double half_cone = 0.6;  ///< rad: a landmark this close to the heading is seen as is
};

/// @brief Heading (rad) the slave at `position` facing `heading` should turn to before a scan
/// so that a landmark of `landmarks` (map frame, floor plane) falls in the RoSi cone; nullopt
/// when one already does or none is in range and `visible(from, to)` (line of sight) holds.
/// The chosen landmark is the one needing the smallest turn.
std::optional<double> scanHeading(const Point2& position, double heading,
                                  const std::vector<Point2>& landmarks,
                                  const std::function<bool(const Point2&, const Point2&)>& visible,
                                  const ScanHeadingParams& params = {});

}  // namespace allocation
}  // namespace coop_mapping
