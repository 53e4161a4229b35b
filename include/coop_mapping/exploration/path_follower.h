// Path follower for the "navigate to the target" step of Fig. 4.6: a pure-pursuit controller
// for the differential-drive Odete2 that turns in place when the next point is far off the
// heading, slows near the goal and stops for obstacles in front (laser) and for other robots
// (their actual positions, position ID 0). ROS-free: the node feeds poses / ranges and
// publishes the command on cmd_vel.
//
// The path is a polyline: progress is the robot's projection onto its segments (searched a
// bounded arc length ahead, so a path folding back on itself is not short-cut), and the
// pursuit point lies `lookahead` metres of arc past that projection. Dense cell paths and
// sparse turning-point paths (simplifyPath) are followed alike.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

struct FollowerParams {
  double max_linear = 0.4;         ///< m/s (Table 4.1 uses 0.2)
  double max_angular = 1.0;        ///< rad/s
  double lookahead = 0.6;          ///< pure-pursuit lookahead (m)
  double goal_tolerance = 0.25;    ///< goal reached within this distance (m)
  double turn_in_place = 0.8;      ///< heading error above which the robot turns on the spot (rad)
  double obstacle_stop = 0.35;     ///< stop when a laser return in the front sector is closer (m)
  double front_half_width = 0.30;  ///< half width of the front corridor checked (m)
  double robot_stop = 1.0;         ///< stop when another robot ahead is closer (m)
  /// Beyond the thesis: when a laser return in the front box stops the pursuit command, or
  /// the command's arc would bring the body onto a return within 0.5 s, the follower looks for
  /// a short arc the body can drive without touching any return (a doorway entered
  /// off-centre, a path along a wall). The body: a disc of this radius (m; 0: off, the
  /// robot only stops) centred `body_offset` m ahead of base_link (the URDF collision cylinder).
  double body_radius = 0.0;
  double body_offset = 0.0;
  double body_margin = 0.03;  ///< m kept between the body and every return on an arc
  /// s for which the pursuit command itself must keep the body off the returns (with
  /// body_radius > 0); 0: the pursuit is stopped by the front box only, and the body disc is
  /// used for the escape arcs when it stops it.
  double body_lookahead = 0.5;
  double escape_horizon = 1.5;  ///< s of each candidate arc checked
  /// Beyond the thesis (regulated pure pursuit): in a narrow place -- a laser return closer
  /// than `narrow_clearance` m to the body centre, or one seen there within the last
  /// `narrow_hold` m driven -- the pursuit point is `narrow_lookahead` m ahead and the speed
  /// at most `narrow_speed`. The follower then tracks the path instead of cutting its corners:
  /// a doorway 10 cm wider than the body, with a turn right behind it, is passed without
  /// touching a jamb (which the laser no longer sees once it is beside the body; hence the
  /// hold). 0: off.
  double narrow_clearance = 0.0;
  double narrow_lookahead = 0.25;  ///< m
  double narrow_speed = 0.15;      ///< m/s
  double narrow_hold = 0.8;        ///< m driven (the body length and a margin)
  /// Beyond the thesis: the front box is this wide (half width, m) for returns that are no
  /// known robot's (farther than `robot_return_radius` from every position given with
  /// setKnownRobots()): walls and door jambs stop the whole body (the body radius), while a
  /// robot the path leads round still only stops the `front_half_width` box (a detour passes
  /// close). 0: front_half_width for every return.
  double wall_half_width = 0.0;
  double robot_return_radius = 0.6;  ///< m: a return this near a known robot is the robot's
};

/// Reads the follower's parameters by their yaml / ROS names (`max_linear`, `lookahead`, ...,
/// `narrow_clearance`); `get(key, &value)` leaves the value unchanged when the key is absent.
/// One list for master_explorer, slave_agent and coop_sim's robot configuration.
void readFollowerParams(const std::function<void(const char* key, double* value)>& get,
                        FollowerParams* params);
/// Empty when the parameters are usable, else what is wrong (one line).
std::string followerParamsError(const FollowerParams& params);

struct FollowerCommand {
  double linear = 0.0;
  double angular = 0.0;
  bool reached = false;
  bool blocked = false;  ///< stopped for an obstacle or another robot
  bool escaped = false;  ///< the pursuit command was blocked; a free arc replaced it
};

class PathFollower {
 public:
  explicit PathFollower(const FollowerParams& params = FollowerParams{}) : params_(params) {}
  /// @brief Sets a new path (world frame); clears progress.
  void setPath(const std::vector<Point2D>& path);
  const std::vector<Point2D>& path() const { return path_; }
  bool active() const { return !path_.empty(); }
  /// @brief Index of the first point of the path segment the robot is on (its projection);
  /// points before it are behind the robot.
  size_t progressIndex() const { return index_; }
  /// @brief Arc length (m) from the path start to the robot's projection onto the path.
  double progress() const { return progress_; }
  void clear() {
    path_.clear();
    cumulative_.clear();
    index_ = 0;
    fraction_ = 0.0;
    progress_ = 0.0;
  }

  /// @brief One control step. `obstacles` are laser end points in the robot frame (x forward);
  /// `other_robots` are positions in the world frame.
  FollowerCommand update(const Pose2D& pose, const std::vector<Point2D>& obstacles,
                         const std::vector<Point2D>& other_robots);
  /// @brief Every robot whose position is known (world frame): their returns keep the narrow
  /// front box (FollowerParams::wall_half_width). Kept until the next call.
  void setKnownRobots(const std::vector<Point2D>& robots) { known_robots_ = robots; }
  /// @brief Half width of the front box for return `o` (robot frame) seen from `pose`.
  double frontHalfWidth(const Pose2D& pose, const Point2D& o) const;
  /// @brief Remaining path length from `pose` (m): to its projection onto the path, then
  /// along the path to the end.
  double remaining(const Pose2D& pose) const;
  /// @brief The point `arc` metres along the path from its start (clamped to the ends).
  Point2D pointAt(double arc) const;

 private:
  /// Moves the projection (index_, fraction_, progress_) to the closest point of the path
  /// within a bounded arc length ahead of the current one (never backwards).
  void project(const Point2D& p);
  /// True in a narrow place (FollowerParams::narrow_clearance); updates the hold.
  bool narrowPlace(const Point2D& p, const std::vector<Point2D>& obstacles);
  /// The best free arc towards `target` (world) when the pursuit command is blocked by a
  /// return in the front box; false when every candidate touches a return.
  /// True when the arc (v, w) driven for `horizon` s keeps the body off the returns; its end
  /// pose (robot frame of now) in *end_*.
  bool arcClear(double v, double w, double horizon, const std::vector<Point2D>& obstacles,
                double* end_x = nullptr, double* end_y = nullptr, double* end_th = nullptr) const;
  bool escapeArc(const Pose2D& pose, const Point2D& target, const std::vector<Point2D>& obstacles,
                 FollowerCommand* cmd) const;

  FollowerParams params_;
  std::vector<Point2D> path_;
  std::vector<double> cumulative_;  ///< arc length at each path point
  size_t index_ = 0;                ///< segment [index_, index_ + 1] holding the projection
  double fraction_ = 0.0;           ///< position of the projection on that segment, [0, 1]
  double progress_ = 0.0;           ///< arc length at the projection
  double travelled_ = 0.0;          ///< m driven, summed over update() poses (the hold's odometer)
  Point2D last_pose_{};
  bool has_last_pose_ = false;
  double narrow_until_ = -1.0;         ///< narrow mode until travelled_ reaches this (m)
  std::vector<Point2D> known_robots_;  ///< setKnownRobots()
};

}  // namespace exploration
}  // namespace coop_mapping
