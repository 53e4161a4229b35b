// Navigation supervision for the "navigate to the target" step of Figs. 4.6 / 4.8: follows a
// path with the pure-pursuit exploration::PathFollower and watches it -- progress and stuck
// detection, blocked by a robot (wait, then replan around the robots), an obstacle touching
// the front (back off, then replan), a time budget. ROS-free with an injected clock (`now`, s):
// the caller feeds poses, laser end points and the positions of the robots it yields to, and
// sends the returned velocity command. It knows paths, not tasks: replanning goes through a
// callback (the caller's planner), and what an event means for the mission is the caller's
// business. The thesis only says that robots yield to higher-priority ones (4.3.3); the
// recovery rules (wait, replan around the robots, reverse) are ours. One class for both robot
// types, with two parameter sets: the slave's (SlaveTaskExecutor: replans around robots, backs
// off when stuck) and the master's (MasterExplorationLoop: progress and timeouts on the
// odometry's driven time, a target given up when stuck or blocked; ProgressClock).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/exploration/path_follower.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace navigation {

struct SupervisorParams {
  exploration::FollowerParams follower;
  /// s without progress while a motion is commanded before STUCK.
  double stuck_time = 6.0;
  double progress_distance = 0.15;  ///< m moved since the last progress that count as progress
  double progress_turn = 0.5;       ///< rad turned since the last progress that count as progress
  /// A step the follower reports blocked (waiting for a robot or an obstacle) counts as
  /// progress: waiting is handled by replan_after / blocked_timeout, not by the stuck rule.
  bool blocked_is_progress = true;
  /// STUCK: reverse for back_off_time, then replan (true); or only report it (false: the
  /// caller gives the goal up).
  bool stuck_backs_off = true;
  /// s blocked before reacting: replan around the robots, or back off first when an obstacle
  /// touches the front (closer than follower.obstacle_stop). <= 0: never.
  double replan_after = 3.0;
  /// s blocked without a break before BLOCKED_TIMEOUT (<= 0: never).
  double blocked_timeout = 0.0;
  /// Beyond the thesis: a turn on the spot the robot does not make (the heading moves less
  /// than 0.05 rad in this many s on the progress clock: the body disc, a little ahead of the
  /// wheel axis, swings into a wall or a robot beside it that the laser does not see) is made
  /// the other way round, once per turn. <= 0: off.
  double held_turn_time = 2.0;
  double back_off_time = 2.0;   ///< s of reversing
  double back_off_speed = 0.1;  ///< m/s while reversing
  /// s from start() before BUDGET_EXCEEDED (<= 0: no budget; start() may give its own).
  /// Replans keep the budget.
  double budget = 300.0;
};

/// Where and on which clock progress, stuck and the budget are measured when not at the
/// follower's pose on the step's clock (the master: on its odometry, whose driven time leaves
/// out the time a starved driver did not integrate; MasterExplorationLoop::onOdometry()).
struct ProgressClock {
  exploration::Pose2D pose;  ///< where progress is measured
  double driven = 0.0;       ///< s of driven time so far (the caller's counter)
  /// The stuck and budget timers count min(clock, driven time) since their start.
  bool use_driven = false;
};

/// What one step did. FOLLOWING / BLOCKED / BACKING_OFF continue by themselves; ARRIVED,
/// STUCK (without stuck_backs_off), BUDGET_EXCEEDED and BLOCKED_TIMEOUT need the caller.
enum class NavEvent {
  IDLE,                  ///< no navigation started
  FOLLOWING,             ///< driving along the path
  BLOCKED,               ///< the follower stopped for a robot or an obstacle; waiting
  ARRIVED,               ///< the goal is reached (the command is a stop)
  REPLAN_AROUND_ROBOTS,  ///< blocked for replan_after by a robot: replanned around the robots
  OBSTACLE_AHEAD,        ///< blocked for replan_after by an obstacle at the front: backing off
  BACKING_OFF,           ///< reversing (after STUCK or OBSTACLE_AHEAD); a replan follows
  STUCK,                 ///< no progress for stuck_time
  BUDGET_EXCEEDED,       ///< the time budget is used up (the command is a stop)
  BLOCKED_TIMEOUT,       ///< blocked for blocked_timeout (the command is a stop)
};

const char* navEventName(NavEvent e);

struct NavStep {
  double linear = 0.0;   ///< m/s
  double angular = 0.0;  ///< rad/s
  NavEvent event = NavEvent::IDLE;
  std::string reason;      ///< one line for the log (empty for FOLLOWING / BLOCKED / BACKING_OFF)
  bool replanned = false;  ///< the replanner gave a new path in this step
  double still = 0.0;      ///< STUCK: s without progress (on the clock of the ProgressClock)
};

/// Plans around the other robots from `pose` to the caller's goal; nullopt: no path (the old
/// path is kept).
using Replanner = std::function<std::optional<std::vector<exploration::Point2D>>(
    const exploration::Pose2D& pose)>;

class NavigationSupervisor {
 public:
  explicit NavigationSupervisor(const SupervisorParams& params = SupervisorParams{});
  const SupervisorParams& params() const { return params_; }
  void setReplanner(Replanner replanner) { replanner_ = std::move(replanner); }

  /// @brief Starts a navigation along `path` (world frame) from `pose`: the budget, progress
  /// and blocked timers start at `now`. A back-off in progress (the robot was stuck where it
  /// is) continues and its replan goes to the new path's goal through the replanner.
  /// `budget` >= 0 replaces params().budget for this navigation (0: none); `progress`: see
  /// ProgressClock (nullptr: progress at `pose`, timers on `now`).
  void start(const std::vector<exploration::Point2D>& path, const exploration::Pose2D& pose,
             double now, double budget = -1.0, const ProgressClock* progress = nullptr);
  /// @brief Replaces the path (a replan by the caller); timers and budget continue.
  void setPath(const std::vector<exploration::Point2D>& path) { follower_.setPath(path); }
  /// @brief Every robot whose position is known (world frame; FollowerParams::wall_half_width).
  void setKnownRobots(const std::vector<exploration::Point2D>& robots) {
    follower_.setKnownRobots(robots);
  }
  /// @brief Ends the navigation (path cleared, nothing pending).
  void clear();
  bool started() const { return started_; }
  /// @brief The robot moved in a way the follower does not command (e.g. turning on the spot
  /// at the goal): no stuck detection before stuck_time from `now`.
  void markProgress(double now) { progress_time_ = now; }
  /// @brief Moves every timer `dt` s later (time the robot could not act, e.g. a late driver).
  void shift(double dt);
  /// @brief One control step. `obstacles`: laser end points in the robot frame (x forward);
  /// `yield_to`: world positions of the robots this one stops for. A non-finite pose gives a
  /// stop and BLOCKED with a reason, changing nothing. `progress`: see ProgressClock.
  NavStep step(const exploration::Pose2D& pose, const std::vector<exploration::Point2D>& obstacles,
               const std::vector<exploration::Point2D>& yield_to, double now,
               const ProgressClock* progress = nullptr);

  const exploration::PathFollower& follower() const { return follower_; }
  bool backingOff(double now) const { return now < back_off_until_; }

 private:
  void replan(const exploration::Pose2D& pose, NavStep* out);
  /// s since (`since`, `since_driven`) on the clock of `progress` (see ProgressClock).
  double elapsed(double since, double since_driven, double now,
                 const ProgressClock* progress) const;
  /// The reaction to a follower step that stopped (blocked); may change *out.
  void onBlocked(const exploration::Pose2D& pose,
                 const std::vector<exploration::Point2D>& obstacles, double front, double now,
                 NavStep* out);

  SupervisorParams params_;
  exploration::PathFollower follower_;
  Replanner replanner_;
  bool started_ = false;
  double start_time_ = 0.0, start_driven_ = 0.0;
  double budget_ = 0.0;
  double progress_time_ = 0.0, progress_driven_ = 0.0;
  exploration::Pose2D progress_pose_;
  bool blocked_ = false;         ///< blocked and not yet reacted to (replan_after)
  bool blocked_spell_ = false;   ///< blocked without a break (blocked_timeout)
  double blocked_since_ = 0.0;   ///< start of the blocked spell replan_after counts
  double blocked_origin_ = 0.0;  ///< start of the blocked spell blocked_timeout counts
  double back_off_until_ = -1e300;
  bool replan_pending_ = false;
  // held turn on the spot (held_turn_time)
  bool turning_ = false;
  double turn_since_ = 0.0, turn_since_driven_ = 0.0, turn_theta_ = 0.0;
  int turn_sign_ = 0;  ///< the direction forced after a held turn (0: the follower's)
  bool turn_reversed_ = false;
  /// Applies held_turn_time to a follower command; true when it reversed the turn now.
  bool heldTurn(const exploration::Pose2D& at, double now, const ProgressClock* progress,
                exploration::FollowerCommand* cmd);
};

}  // namespace navigation
}  // namespace coop_mapping
