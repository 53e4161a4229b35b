// Navigation supervision (see navigation_supervisor.h).
#include "coop_mapping/navigation/navigation_supervisor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace coop_mapping {
namespace navigation {
namespace ex = exploration;

namespace {

std::string format(const char* fmt, double a, double b, double c) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

bool finitePose(const ex::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

const char* navEventName(NavEvent e) {
  switch (e) {
    case NavEvent::IDLE:
      return "IDLE";
    case NavEvent::FOLLOWING:
      return "FOLLOWING";
    case NavEvent::BLOCKED:
      return "BLOCKED";
    case NavEvent::ARRIVED:
      return "ARRIVED";
    case NavEvent::REPLAN_AROUND_ROBOTS:
      return "REPLAN_AROUND_ROBOTS";
    case NavEvent::OBSTACLE_AHEAD:
      return "OBSTACLE_AHEAD";
    case NavEvent::BACKING_OFF:
      return "BACKING_OFF";
    case NavEvent::STUCK:
      return "STUCK";
    case NavEvent::BUDGET_EXCEEDED:
      return "BUDGET_EXCEEDED";
    case NavEvent::BLOCKED_TIMEOUT:
      return "BLOCKED_TIMEOUT";
  }
  return "?";
}

NavigationSupervisor::NavigationSupervisor(const SupervisorParams& params)
    : params_(params), follower_(params.follower) {}

void NavigationSupervisor::start(const std::vector<ex::Point2D>& path, const ex::Pose2D& pose,
                                 double now, double budget, const ProgressClock* progress) {
  follower_.setPath(path);
  started_ = true;
  start_time_ = now;
  budget_ = budget >= 0.0 ? budget : params_.budget;
  progress_time_ = now;
  progress_pose_ = progress ? progress->pose : pose;
  start_driven_ = progress_driven_ = progress ? progress->driven : 0.0;
  blocked_ = false;
  blocked_spell_ = false;
  turning_ = false;
}

void NavigationSupervisor::clear() {
  follower_.clear();
  started_ = false;
  blocked_ = false;
  blocked_spell_ = false;
  turning_ = false;
}

bool NavigationSupervisor::heldTurn(const ex::Pose2D& at, double now, const ProgressClock* progress,
                                    ex::FollowerCommand* cmd) {
  const bool on_the_spot = !cmd->blocked && cmd->linear == 0.0 && cmd->angular != 0.0;
  if (!(params_.held_turn_time > 0.0) || !on_the_spot) {
    turning_ = false;
    return false;
  }
  const double driven = progress ? progress->driven : 0.0;
  bool reversed = false;
  if (!turning_) {  // a new turn: the follower's direction
    turning_ = true;
    turn_sign_ = 0;
    turn_reversed_ = false;
    turn_since_ = now;
    turn_since_driven_ = driven;
    turn_theta_ = at.theta;
  } else if (std::fabs(ex::normalizeAngle(at.theta - turn_theta_)) > 0.05) {
    turn_since_ = now;  // it turns
    turn_since_driven_ = driven;
    turn_theta_ = at.theta;
  } else if (!turn_reversed_ &&
             elapsed(turn_since_, turn_since_driven_, now, progress) > params_.held_turn_time) {
    turn_sign_ = cmd->angular > 0.0 ? -1 : 1;
    turn_reversed_ = reversed = true;
    turn_since_ = now;
    turn_since_driven_ = driven;
  }
  if (turn_sign_ != 0) cmd->angular = turn_sign_ * std::fabs(cmd->angular);
  return reversed;
}

void NavigationSupervisor::shift(double dt) {
  start_time_ += dt;
  progress_time_ += dt;
  blocked_since_ += dt;
  blocked_origin_ += dt;
  if (back_off_until_ > -1e299) back_off_until_ += dt;
}

double NavigationSupervisor::elapsed(double since, double since_driven, double now,
                                     const ProgressClock* progress) const {
  const double clock = now - since;
  return progress && progress->use_driven ? std::min(clock, progress->driven - since_driven)
                                          : clock;
}

void NavigationSupervisor::replan(const ex::Pose2D& pose, NavStep* out) {
  if (!replanner_) return;
  if (auto path = replanner_(pose)) {
    follower_.setPath(*path);
    out->replanned = true;
  }
}

NavStep NavigationSupervisor::step(const ex::Pose2D& pose,
                                   const std::vector<ex::Point2D>& obstacles,
                                   const std::vector<ex::Point2D>& yield_to, double now,
                                   const ProgressClock* progress) {
  NavStep out;
  if (!started_) return out;
  const ex::Pose2D& at = progress ? progress->pose : pose;  // where progress is measured
  if (!finitePose(pose) || !finitePose(at) || !std::isfinite(now) ||
      (progress && !std::isfinite(progress->driven))) {
    out.event = NavEvent::BLOCKED;
    out.reason = "non-finite pose or time; stopped";
    return out;
  }
  const double driven = progress ? progress->driven : 0.0;
  const double used = elapsed(start_time_, start_driven_, now, progress);
  if (budget_ > 0.0 && used > budget_) {
    out.event = NavEvent::BUDGET_EXCEEDED;
    char buf[128];
    std::snprintf(buf, sizeof(buf), "navigation budget of %.0f s used up (%.0f s since the start)",
                  budget_, used);
    out.reason = buf;
    return out;
  }
  if (now < back_off_until_) {  // reversing a little, then replanning
    out.linear = -params_.back_off_speed;
    out.event = NavEvent::BACKING_OFF;
    progress_time_ = now;
    progress_driven_ = driven;
    progress_pose_ = at;
    return out;
  }
  if (replan_pending_) {
    replan_pending_ = false;
    replan(pose, &out);
  }
  auto cmd = follower_.update(pose, obstacles, yield_to);
  if (cmd.reached) {
    out.event = NavEvent::ARRIVED;
    return out;
  }
  if (heldTurn(at, now, progress, &cmd))
    out.reason = format("turn on the spot held for %.1f s at (%.2f, %.2f); turning the other way",
                        params_.held_turn_time, pose.x, pose.y);
  // No progress although motion is commanded (e.g. a wall grazed at the side, outside the
  // front stop box, or a body the laser does not see). Turning counts as progress.
  if ((cmd.blocked && params_.blocked_is_progress) ||
      std::hypot(at.x - progress_pose_.x, at.y - progress_pose_.y) > params_.progress_distance ||
      std::fabs(ex::normalizeAngle(at.theta - progress_pose_.theta)) > params_.progress_turn) {
    progress_time_ = now;
    progress_driven_ = driven;
    progress_pose_ = at;
  } else if (elapsed(progress_time_, progress_driven_, now, progress) > params_.stuck_time) {
    out.event = NavEvent::STUCK;
    const double still = elapsed(progress_time_, progress_driven_, now, progress);
    out.still = still;
    out.reason = format(params_.stuck_backs_off
                            ? "no progress for %.1f s at (%.2f, %.2f); reversing, then replanning"
                            : "no progress for %.1f s at (%.2f, %.2f)",
                        still, pose.x, pose.y);
    if (params_.stuck_backs_off) {
      back_off_until_ = now + params_.back_off_time;
      replan_pending_ = true;
    }
    progress_time_ = now;
    progress_driven_ = driven;
    return out;
  }
  out.linear = cmd.linear;
  out.angular = cmd.angular;
  out.event = NavEvent::FOLLOWING;
  if (!cmd.blocked) {
    blocked_ = false;
    blocked_spell_ = false;
    return out;
  }
  out.event = NavEvent::BLOCKED;
  double front = 1e9;
  for (const auto& o : obstacles)
    if (o.x > 0.0 && std::fabs(o.y) < follower_.frontHalfWidth(pose, o))
      front = std::min(front, o.x);
  onBlocked(pose, obstacles, front, now, &out);
  return out;
}

void NavigationSupervisor::onBlocked(const ex::Pose2D& pose,
                                     const std::vector<ex::Point2D>& obstacles, double front,
                                     double now, NavStep* out) {
  if (!blocked_spell_) blocked_origin_ = now;
  blocked_spell_ = true;
  if (params_.blocked_timeout > 0.0 && now - blocked_origin_ > params_.blocked_timeout) {
    out->linear = out->angular = 0.0;
    out->event = NavEvent::BLOCKED_TIMEOUT;
    out->reason =
        format("blocked for %.1f s at (%.2f, %.2f)", now - blocked_origin_, pose.x, pose.y);
    return;
  }
  if (!blocked_) blocked_since_ = now;
  blocked_ = true;
  if (params_.replan_after <= 0.0 || now - blocked_since_ <= params_.replan_after) return;
  // A robot in the way (one this robot yields to, or one parked on the path) is avoided by
  // replanning around the robots; an obstacle touching the front (a cut corner) needs a short
  // reverse first.
  bool obstacle = false;
  for (const auto& o : obstacles)
    if (o.x > 0.0 && o.x < params_.follower.obstacle_stop &&
        std::fabs(o.y) < follower_.frontHalfWidth(pose, o))
      obstacle = true;
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "blocked for %.1f s at (%.2f, %.2f) by %s (front %.2f m); %sreplanning around "
                "the robots",
                now - blocked_since_, pose.x, pose.y, obstacle ? "an obstacle" : "a robot", front,
                obstacle ? "reversing, then " : "");
  out->reason = buf;
  if (obstacle) {
    out->event = NavEvent::OBSTACLE_AHEAD;
    back_off_until_ = now + params_.back_off_time;
    replan_pending_ = true;
  } else {
    out->event = NavEvent::REPLAN_AROUND_ROBOTS;
    replan(pose, out);
  }
  blocked_ = false;
}

}  // namespace navigation
}  // namespace coop_mapping
