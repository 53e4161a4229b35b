// Recent laser returns for the follower (see obstacle_memory.h).
#include "coop_mapping/navigation/obstacle_memory.h"

#include <cmath>

namespace coop_mapping {
namespace navigation {
namespace ex = exploration;

namespace {

bool finitePose(const ex::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

void ObstacleMemory::add(const ex::Pose2D& pose, const std::vector<ex::Point2D>& points,
                         double now) {
  if (!finitePose(pose) || !std::isfinite(now)) return;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  std::vector<ex::Point2D> world;
  for (const auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::hypot(p.x, p.y) > radius_) continue;
    world.push_back(ex::Point2D{pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y});
  }
  if (!scans_.empty() && now < scans_.back().first) scans_.clear();  // the clock went back
  scans_.emplace_back(now, std::move(world));
}

std::vector<ex::Point2D> ObstacleMemory::around(const ex::Pose2D& pose, double now) {
  std::vector<ex::Point2D> out;
  if (!finitePose(pose) || !std::isfinite(now)) return out;
  while (!scans_.empty() && now - scans_.front().first > keep_s_) scans_.pop_front();
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const auto& scan : scans_) {
    for (const auto& w : scan.second) {
      const double dx = w.x - pose.x, dy = w.y - pose.y;
      if (dx * dx + dy * dy > radius_ * radius_) continue;
      out.push_back(ex::Point2D{c * dx + s * dy, -s * dx + c * dy});
    }
  }
  return out;
}

}  // namespace navigation
}  // namespace coop_mapping
