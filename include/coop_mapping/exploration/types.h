// Small value types shared by the ROS-free exploration library (thesis chapter 4).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace coop_mapping {
namespace exploration {

/// A grid cell (column x, row y); row 0 is at the grid origin (nav_msgs/OccupancyGrid order).
struct Cell {
  int x = 0;
  int y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// A point in the grid's world frame (metres).
struct Point2D {
  double x = 0.0;
  double y = 0.0;
};

/// A planar pose in the grid's world frame (metres, radians).
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

inline double distance(const Point2D& a, const Point2D& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
inline double normalizeAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// One planar laser scan as the LMS200 delivers it (sensor_msgs/LaserScan fields).
struct LaserScan2D {
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_min = 0.0;
  double range_max = 8.0;
  std::vector<float> ranges;
};

/// A landmark of the feature-based map projected to the floor plane, used by eq. 4.3.
struct Landmark2D {
  double x = 0.0;
  double y = 0.0;
  double weight = 1.0;  ///< scales vis_j (e.g. detection confidence); 1 by default
};

/// A target reserved by a robot (its "acknowledgement", position ID 1), used by eq. 4.4.
struct Reservation {
  std::string robot;
  Point2D target;
  double sensor_range = 4.0;  ///< regions within this distance of target get E^cor = 0
};

}  // namespace exploration
}  // namespace coop_mapping
