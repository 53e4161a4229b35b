// Pure-pursuit path follower with obstacle / robot stop (Fig. 4.6 "navigate to the target").
#include "coop_mapping/exploration/path_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace exploration {

void PathFollower::setPath(const std::vector<Point2D>& path) {
  path_ = path;
  cumulative_.assign(path_.size(), 0.0);
  for (size_t i = 1; i < path_.size(); ++i)
    cumulative_[i] = cumulative_[i - 1] + distance(path_[i - 1], path_[i]);
  index_ = 0;
  fraction_ = 0.0;
  progress_ = 0.0;
}

Point2D PathFollower::pointAt(double arc) const {
  if (path_.empty()) return Point2D{};
  if (arc <= 0.0) return path_.front();
  if (arc >= cumulative_.back()) return path_.back();
  // First point with cumulative arc >= arc; the point lies on the segment ending there.
  const size_t j = static_cast<size_t>(
      std::lower_bound(cumulative_.begin(), cumulative_.end(), arc) - cumulative_.begin());
  const size_t i = j == 0 ? 0 : j - 1;
  const double len = cumulative_[j] - cumulative_[i];
  const double f = len > 0.0 ? (arc - cumulative_[i]) / len : 0.0;
  return Point2D{path_[i].x + f * (path_[j].x - path_[i].x),
                 path_[i].y + f * (path_[j].y - path_[i].y)};
}

void PathFollower::project(const Point2D& p) {
  if (path_.size() < 2) return;
  // Segments starting within this arc length ahead of the current projection are searched.
  // The old follower searched the closest path *point* among the next 15 points, which
  // assumed dense (one per cell) paths: with sparse turning points the closest point could
  // lie behind the robot on a long straight run and the pursuit target went backwards.
  const double window = std::max(1.5, 3.0 * params_.lookahead);
  double best = std::numeric_limits<double>::infinity();
  size_t best_i = index_;
  double best_t = fraction_;
  for (size_t i = index_; i + 1 < path_.size() && cumulative_[i] <= progress_ + window; ++i) {
    const Point2D& a = path_[i];
    const Point2D& b = path_[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
    t = std::max(0.0, std::min(1.0, t));
    if (i == index_) t = std::max(t, fraction_);  // progress never goes backwards
    const double d = std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
    if (d < best - 1e-9) {
      best = d;
      best_i = i;
      best_t = t;
    }
  }
  index_ = best_i;
  fraction_ = best_t;
  progress_ = cumulative_[index_] + fraction_ * (cumulative_[index_ + 1] - cumulative_[index_]);
}

double PathFollower::remaining(const Pose2D& pose) const {
  if (path_.empty()) return 0.0;
  const Point2D here = pointAt(progress_);
  return distance(Point2D{pose.x, pose.y}, here) + (cumulative_.back() - progress_);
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
  // Progress: the projection onto the path; pursuit point: lookahead metres of arc past it
  // (narrow_lookahead in a narrow place, see FollowerParams::narrow_clearance).
  project(p);
  const bool narrow = narrowPlace(p, obstacles);
  const double lookahead =
      narrow ? std::min(params_.lookahead, params_.narrow_lookahead) : params_.lookahead;
  const double max_linear =
      narrow ? std::min(params_.max_linear, params_.narrow_speed) : params_.max_linear;
  const Point2D target = pointAt(progress_ + lookahead);
  const double err = normalizeAngle(std::atan2(target.y - p.y, target.x - p.x) - pose.theta);
  if (std::fabs(err) > params_.turn_in_place) {
    cmd.angular = std::copysign(params_.max_angular, err);
  } else {
    cmd.linear = max_linear * (1.0 - 0.5 * std::fabs(err) / params_.turn_in_place);
    cmd.linear = std::min(cmd.linear, 0.6 * to_goal + 0.05);
    cmd.angular = std::max(-params_.max_angular, std::min(params_.max_angular, 2.0 * err));
  }
  if (cmd.linear > 0.0) {
    for (const auto& o : obstacles) {
      if (o.x > 0.0 && o.x < params_.obstacle_stop && std::fabs(o.y) < frontHalfWidth(pose, o)) {
        cmd.linear = 0.0;
        cmd.blocked = true;
        break;
      }
    }
    // With a body model, the pursuit command itself must keep the body off every return for
    // a short look ahead (the front box misses a jamb beside the body while turning into it).
    if (params_.body_radius > 0.0 && params_.body_lookahead > 0.0 && !cmd.blocked &&
        !arcClear(cmd.linear, cmd.angular, params_.body_lookahead, obstacles)) {
      cmd.linear = 0.0;
      cmd.blocked = true;
    }
    if (cmd.blocked && params_.body_radius > 0.0 && escapeArc(pose, target, obstacles, &cmd)) {
      cmd.blocked = false;
      cmd.escaped = true;
    }
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    for (const auto& r : other_robots) {
      const double dx = r.x - p.x, dy = r.y - p.y;
      const double fx = c * dx + s * dy, fy = -s * dx + c * dy;
      if (fx > 0.0 && std::hypot(fx, fy) < params_.robot_stop &&
          std::fabs(fy) < 0.7 * params_.robot_stop) {
        cmd.linear = 0.0;
        cmd.angular = 0.0;
        cmd.blocked = true;
        break;
      }
    }
  }
  return cmd;
}

double PathFollower::frontHalfWidth(const Pose2D& pose, const Point2D& o) const {
  if (!(params_.wall_half_width > params_.front_half_width)) return params_.front_half_width;
  if (std::fabs(o.y) >= params_.wall_half_width) return params_.wall_half_width;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double wx = pose.x + c * o.x - s * o.y, wy = pose.y + s * o.x + c * o.y;
  for (const auto& r : known_robots_)
    if (std::hypot(wx - r.x, wy - r.y) < params_.robot_return_radius)
      return params_.front_half_width;  // the robot's return: a detour round it passes close
  return params_.wall_half_width;
}

bool PathFollower::narrowPlace(const Point2D& p, const std::vector<Point2D>& obstacles) {
  if (!(params_.narrow_clearance > 0.0)) return false;
  if (has_last_pose_) travelled_ += distance(p, last_pose_);
  last_pose_ = p;
  has_last_pose_ = true;
  double d = 1e9;
  for (const auto& o : obstacles) d = std::min(d, std::hypot(o.x - params_.body_offset, o.y));
  if (d < params_.narrow_clearance) narrow_until_ = travelled_ + params_.narrow_hold;
  return travelled_ <= narrow_until_;
}

void readFollowerParams(const std::function<void(const char* key, double* value)>& get,
                        FollowerParams* p) {
  get("max_linear", &p->max_linear);
  get("max_angular", &p->max_angular);
  get("lookahead", &p->lookahead);
  get("goal_tolerance", &p->goal_tolerance);
  get("obstacle_stop", &p->obstacle_stop);
  get("front_half_width", &p->front_half_width);
  get("wall_half_width", &p->wall_half_width);
  get("robot_return_radius", &p->robot_return_radius);
  get("robot_stop", &p->robot_stop);
  get("body_radius", &p->body_radius);
  get("body_offset", &p->body_offset);
  get("body_lookahead", &p->body_lookahead);
  get("narrow_clearance", &p->narrow_clearance);
  get("narrow_lookahead", &p->narrow_lookahead);
  get("narrow_speed", &p->narrow_speed);
  get("narrow_hold", &p->narrow_hold);
}

std::string followerParamsError(const FollowerParams& p) {
  if (!(p.max_linear > 0.0) || !(p.max_angular > 0.0) || !(p.lookahead > 0.0))
    return "max_linear, max_angular and lookahead must be positive";
  if (!(p.goal_tolerance > 0.0) || !(p.obstacle_stop >= 0.0) || !(p.front_half_width >= 0.0) ||
      !(p.robot_stop >= 0.0))
    return "goal_tolerance must be positive, obstacle_stop, front_half_width and robot_stop >= 0";
  if (!(p.wall_half_width >= 0.0) || !(p.robot_return_radius >= 0.0))
    return "wall_half_width and robot_return_radius must be >= 0";
  if (!(p.body_radius >= 0.0) || !std::isfinite(p.body_offset) || !(p.body_lookahead >= 0.0))
    return "body_radius and body_lookahead must be >= 0 and body_offset finite";
  if (!(p.narrow_clearance >= 0.0) || !(p.narrow_lookahead > 0.0) || !(p.narrow_speed > 0.0) ||
      !(p.narrow_hold >= 0.0))
    return "narrow_clearance and narrow_hold must be >= 0, narrow_lookahead and narrow_speed "
           "positive";
  return "";
}

namespace {

double nearestReturn(const std::vector<Point2D>& obstacles, double cx, double cy) {
  double d = 1e9;
  for (const auto& o : obstacles) d = std::min(d, std::hypot(o.x - cx, o.y - cy));
  return d;
}

}  // namespace

bool PathFollower::arcClear(double v, double w, double horizon,
                            const std::vector<Point2D>& obstacles, double* end_x, double* end_y,
                            double* end_th) const {
  // The arc (v, w) integrated in the robot frame of now (x forward) in 0.1 s steps. Clear when
  // the body disc keeps body_radius + body_margin from every return at each step, or --
  // already closer than that -- never gets closer than it is now (moving away from a wall it
  // grazes). Returns the laser sees only count; a body beside the laser's field of view is the
  // driver's collision check's business.
  const double clear = params_.body_radius + params_.body_margin;
  const double limit = std::min(clear, nearestReturn(obstacles, params_.body_offset, 0.0));
  const double dt = 0.1;
  const int steps = std::max(1, static_cast<int>(std::ceil(horizon / dt)));
  double x = 0.0, y = 0.0, th = 0.0;
  for (int i = 0; i < steps; ++i) {
    th += w * dt;
    x += v * std::cos(th) * dt;
    y += v * std::sin(th) * dt;
    const double d = nearestReturn(obstacles, x + params_.body_offset * std::cos(th),
                                   y + params_.body_offset * std::sin(th));
    if (d < limit) return false;
  }
  if (end_x) *end_x = x;
  if (end_y) *end_y = y;
  if (end_th) *end_th = th;
  return true;
}

bool PathFollower::escapeArc(const Pose2D& pose, const Point2D& target,
                             const std::vector<Point2D>& obstacles, FollowerCommand* cmd) const {
  // Candidate arcs (v, w) checked for escape_horizon s (arcClear()). Among the clear arcs
  // that end nearer to the pursuit point than the robot is (no wandering round an obstacle),
  // the one whose end heading points best at the pursuit point wins (ties: the faster).
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double tx = c * (target.x - pose.x) + s * (target.y - pose.y);
  const double ty = -s * (target.x - pose.x) + c * (target.y - pose.y);
  double best = 1e9;
  bool found = false;
  for (double vf : {0.5, 0.25}) {
    const double v = vf * params_.max_linear;
    for (int k = -4; k <= 4; ++k) {
      const double w = params_.max_angular * k / 4.0;
      double x = 0.0, y = 0.0, th = 0.0;
      if (!arcClear(v, w, params_.escape_horizon, obstacles, &x, &y, &th)) continue;
      if (std::hypot(tx - x, ty - y) > std::hypot(tx, ty) - 0.05) continue;
      const double err = std::fabs(normalizeAngle(std::atan2(ty - y, tx - x) - th));
      const double score = err + 0.05 * (1.0 - vf);
      if (score < best) {
        best = score;
        found = true;
        cmd->linear = v;
        cmd->angular = w;
      }
    }
  }
  return found;
}

}  // namespace exploration
}  // namespace coop_mapping
