#include "coop_mapping/allocation/scan_heading.h"

#include <cmath>

namespace coop_mapping {
namespace allocation {

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

std::optional<double> scanHeading(const Point2& position, double heading,
                                  const std::vector<Point2>& landmarks,
                                  const std::function<bool(const Point2&, const Point2&)>& visible,
                                  const ScanHeadingParams& params) {
  if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(heading))
    return std::nullopt;
  std::optional<double> best;
  double best_turn = 0.0;
  for (const auto& l : landmarks) {
    const double dx = l.x - position.x, dy = l.y - position.y;
    const double d = std::hypot(dx, dy);
    if (!std::isfinite(d) || d < params.min_range || d > params.max_range) continue;
    if (visible && !visible(position, l)) continue;
    const double bearing = std::atan2(dy, dx);
    const double turn = std::fabs(wrap(bearing - heading));
    if (turn <= params.half_cone) return std::nullopt;  // already in the cone
    if (!best || turn < best_turn) {
      best = bearing;
      best_turn = turn;
    }
  }
  return best;
}

}  // namespace allocation
}  // namespace coop_mapping
