// Pure-pursuit path follower with obstacle / robot stop (Fig. 4.6 "navigate to the target").
#include "coop_mapping/exploration/path_follower.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace exploration {

void PathFollower::setPath(const std::vector<Point2D>& path) {
  path_ = path;
  index_ = 0;
}

double PathFollower::remaining(const Pose2D& pose) const {
  if (path_.empty()) return 0.0;
  double len = distance(Point2D{pose.x, pose.y}, path_[std::min(index_, path_.size() - 1)]);
  for (size_t i = index_ + 1; i < path_.size(); ++i) len += distance(path_[i - 1], path_[i]);
  return len;
}

FollowerCommand PathFollower::update(const Pose2D& pose, const std::vector<Point2D>& obstacles,
                                     const std::vector<Point2D>& other_robots) {
  FollowerCommand cmd;
  if (path_.empty()) {
    cmd.reached = true;
    return cmd;
  }
  const Point2D p{pose.x, pose.y};
  const double to_goal = distance(p, path_.back());
  if (to_goal <= params_.goal_tolerance) {
    cmd.reached = true;
    clear();
    return cmd;
  }
  // Progress: the closest path point in a forward window.
  const size_t window = std::min(path_.size(), index_ + 15);
  double best = distance(p, path_[index_]);
  for (size_t i = index_ + 1; i < window; ++i) {
    const double d = distance(p, path_[i]);
    if (d < best) {
      best = d;
      index_ = i;
    }
  }
  // Lookahead point.
  size_t t = index_;
  while (t + 1 < path_.size() && distance(p, path_[t]) < params_.lookahead) ++t;
  const Point2D& target = path_[t];
  const double err = normalizeAngle(std::atan2(target.y - p.y, target.x - p.x) - pose.theta);
  if (std::fabs(err) > params_.turn_in_place) {
    cmd.angular = std::copysign(params_.max_angular, err);
  } else {
    cmd.linear = params_.max_linear * (1.0 - 0.5 * std::fabs(err) / params_.turn_in_place);
    cmd.linear = std::min(cmd.linear, 0.6 * to_goal + 0.05);
    cmd.angular = std::max(-params_.max_angular, std::min(params_.max_angular, 2.0 * err));
  }
  if (cmd.linear > 0.0) {
    for (const auto& o : obstacles) {
      if (o.x > 0.0 && o.x < params_.obstacle_stop && std::fabs(o.y) < params_.front_half_width) {
        cmd.linear = 0.0;
        cmd.blocked = true;
        break;
      }
    }
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    for (const auto& r : other_robots) {
      const double dx = r.x - p.x, dy = r.y - p.y;
      const double fx = c * dx + s * dy, fy = -s * dx + c * dy;
      if (fx > 0.0 && std::hypot(fx, fy) < params_.robot_stop && std::fabs(fy) < 0.7 * params_.robot_stop) {
        cmd.linear = 0.0;
        cmd.angular = 0.0;
        cmd.blocked = true;
        break;
      }
    }
  }
  return cmd;
}

}  // namespace exploration
}  // namespace coop_mapping
