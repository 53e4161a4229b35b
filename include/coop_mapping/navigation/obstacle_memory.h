// Recent laser returns kept in the world frame for the path follower's body check: what the
// laser saw a moment ago still counts once it is beside or behind the sensor's field of view.
// An LMS200 sees 180 deg ahead of its mount 0.30 m in front of base_link; a door jamb the body
// passes leaves that view before the body (a disc reaching 0.35 m behind base_link) clears
// it, and the robot turned into a jamb it no longer saw (the drivers' collision stop, then
// "stuck"). Like costmap_2d's obstacle layer with a short persistence, for the follower only
// (the grid is the planner's business). ROS-free.
#pragma once

#include <deque>
#include <utility>
#include <vector>

#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace navigation {

class ObstacleMemory {
 public:
  /// @brief Returns are kept `keep_s` seconds; only those within `radius` m of the robot are
  /// stored and given back.
  explicit ObstacleMemory(double keep_s = 3.0, double radius = 1.2)
      : keep_s_(keep_s), radius_(radius) {}

  /// @brief The returns of one scan, in the frame of the robot at `base_pose` (x forward).
  /// A non-finite pose or time is ignored.
  void add(const exploration::Pose2D& base_pose, const std::vector<exploration::Point2D>& points,
           double now);
  /// @brief Every kept return within `radius` of the robot at `base_pose`, in its frame
  /// (returns older than keep_s at `now` are dropped first).
  std::vector<exploration::Point2D> around(const exploration::Pose2D& base_pose, double now);
  void clear() { scans_.clear(); }
  size_t scans() const { return scans_.size(); }

 private:
  double keep_s_, radius_;
  std::deque<std::pair<double, std::vector<exploration::Point2D>>> scans_;  // time, world
};

}  // namespace navigation
}  // namespace coop_mapping
