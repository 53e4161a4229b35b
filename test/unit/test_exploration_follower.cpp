// Pure-pursuit path follower (Fig. 4.6 "navigate to the target"): progress by projection onto
// the path polyline, so sparse turning-point paths (simplifyPath) are followed like dense
// cell paths. The robot is a unicycle integrated at 10 Hz (the nodes' control rate).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop_mapping/exploration/path_follower.h"

using namespace coop_mapping::exploration;

namespace {

/// Distance from p to the polyline.
double distanceToPath(const Point2D& p, const std::vector<Point2D>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Point2D& a = path[i];
    const Point2D& b = path[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
    t = std::max(0.0, std::min(1.0, t));
    best = std::min(best, std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y));
  }
  return best;
}

/// Same polyline with a point every `step` metres (what a cell path looks like).
std::vector<Point2D> densify(const std::vector<Point2D>& path, double step) {
  std::vector<Point2D> out{path.front()};
  for (size_t i = 1; i < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil(distance(path[i - 1], path[i]) / step)));
    for (int k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      out.push_back({path[i - 1].x + f * (path[i].x - path[i - 1].x),
                     path[i - 1].y + f * (path[i].y - path[i - 1].y)});
    }
  }
  return out;
}

struct DriveRun {
  bool reached = false;
  double time = 0.0;
  double max_deviation = 0.0;
  bool progress_monotonic = true;
  std::vector<Pose2D> trajectory;
};

/// Drives a unicycle along `path` from `start` for at most `max_time` s (10 Hz).
DriveRun drive(PathFollower& f, const std::vector<Point2D>& path, Pose2D pose, double max_time) {
  DriveRun r;
  f.setPath(path);
  const double dt = 0.1;
  double last_progress = 0.0;
  for (double t = 0.0; t < max_time; t += dt) {
    const FollowerCommand cmd = f.update(pose, {}, {});
    if (cmd.reached) {
      r.reached = true;
      r.time = t;
      break;
    }
    if (f.progress() < last_progress - 1e-9) r.progress_monotonic = false;
    last_progress = f.progress();
    pose.theta = normalizeAngle(pose.theta + cmd.angular * dt);
    pose.x += cmd.linear * dt * std::cos(pose.theta);
    pose.y += cmd.linear * dt * std::sin(pose.theta);
    r.max_deviation = std::max(r.max_deviation, distanceToPath({pose.x, pose.y}, path));
    r.trajectory.push_back(pose);
  }
  return r;
}

FollowerParams params() {
  FollowerParams p;
  p.max_linear = 0.4;
  p.lookahead = 0.6;
  p.goal_tolerance = 0.25;
  return p;
}

}  // namespace

// The bug of the point-based follower: halfway along a long sparse segment the closest path
// *point* is the segment start behind the robot, which became the pursuit target.
TEST(PathFollower, SparseStraightRunKeepsGoingForward) {
  PathFollower f(params());
  f.setPath({{0.0, 0.0}, {10.0, 0.0}});
  const FollowerCommand cmd = f.update({4.9, 0.0, 0.0}, {}, {});
  EXPECT_FALSE(cmd.reached);
  EXPECT_NEAR(cmd.linear, params().max_linear, 1e-9);
  EXPECT_NEAR(cmd.angular, 0.0, 1e-9);
  EXPECT_NEAR(f.progress(), 4.9, 1e-9);
  EXPECT_EQ(f.progressIndex(), 0u);
  EXPECT_NEAR(f.remaining({4.9, 0.0, 0.0}), 5.1, 1e-9);
  // Off the path by 0.3 m: steers back towards the path ahead, not backwards.
  const FollowerCommand back = f.update({6.0, 0.3, 0.0}, {}, {});
  EXPECT_GT(back.linear, 0.0);
  EXPECT_LT(back.angular, 0.0);
  EXPECT_NEAR(f.remaining({6.0, 0.3, 0.0}), 4.0 + 0.3, 1e-9);
}

// An L-shaped corridor path given by its three turning points: the robot reaches the goal and
// never strays further from the polyline than the pure-pursuit corner cut allows. The
// pursuit point is `lookahead` of arc past the projection, so the chord at a right-angle
// corner passes at most lookahead / (2 sqrt 2) = 0.21 m from the corner; the bound leaves
// 0.1 m for the turning lag.
TEST(PathFollower, SparseTurningPointsReachTheGoal) {
  PathFollower f(params());
  const std::vector<Point2D> path{{0.0, 0.0}, {5.0, 0.0}, {5.0, 5.0}};
  const DriveRun r = drive(f, path, {0.0, 0.0, 0.0}, 120.0);
  ASSERT_TRUE(r.reached);
  EXPECT_TRUE(r.progress_monotonic);
  EXPECT_LT(r.max_deviation, params().lookahead / (2.0 * std::sqrt(2.0)) + 0.1);
  // 10 m at 0.4 m/s = 25 s, less the goal tolerance and the corner cut (< 2 x 0.6 m of
  // arc), plus the slow-down near the goal and at the corner.
  EXPECT_GT(r.time,
            (10.0 - params().goal_tolerance - 2.0 * params().lookahead) / params().max_linear);
  EXPECT_LT(r.time, 10.0 / params().max_linear + 10.0);
  EXPECT_FALSE(f.active());
}

// The same polyline as dense cell-like points gives the same trajectory: progress and pursuit
// point depend on the polyline only, not on how it is sampled.
TEST(PathFollower, DenseAndSparsePathsAreFollowedAlike) {
  const std::vector<Point2D> sparse{{0.0, 0.0}, {3.0, 0.0}, {3.0, 2.0}, {6.0, 4.0}};
  PathFollower a(params()), b(params());
  const DriveRun ra = drive(a, sparse, {0.0, 0.0, 0.3}, 120.0);
  const DriveRun rb = drive(b, densify(sparse, 0.1), {0.0, 0.0, 0.3}, 120.0);
  ASSERT_TRUE(ra.reached);
  ASSERT_TRUE(rb.reached);
  EXPECT_NEAR(ra.time, rb.time, 0.15);
  const size_t n = std::min(ra.trajectory.size(), rb.trajectory.size());
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i)
    worst = std::max(worst, std::hypot(ra.trajectory[i].x - rb.trajectory[i].x,
                                       ra.trajectory[i].y - rb.trajectory[i].y));
  EXPECT_LT(worst, 0.01);
}

// A path folding back on itself 0.8 m away (a U-turn in a corridor): the projection is only
// searched a bounded arc ahead, so the robot does not jump to the return leg at the start.
TEST(PathFollower, FoldedPathIsNotShortCut) {
  PathFollower f(params());
  const std::vector<Point2D> path{{0.0, 0.0}, {4.0, 0.0}, {4.0, 0.8}, {0.0, 0.8}};
  const DriveRun r = drive(f, path, {0.0, 0.0, 0.0}, 120.0);
  ASSERT_TRUE(r.reached);
  double max_x_before_return = 0.0;
  for (const auto& p : r.trajectory) {
    if (p.y > 0.4) break;
    max_x_before_return = std::max(max_x_before_return, p.x);
  }
  EXPECT_GT(max_x_before_return, 3.5);
  EXPECT_LT(r.max_deviation, 0.35);
}

TEST(PathFollower, SinglePointEmptyPathAndStops) {
  PathFollower f(params());
  // A one-point path: drive to it.
  const DriveRun r = drive(f, {{2.0, 1.0}}, {0.0, 0.0, 0.0}, 60.0);
  EXPECT_TRUE(r.reached);
  // No path: nothing to do.
  PathFollower g(params());
  EXPECT_TRUE(g.update({0.0, 0.0, 0.0}, {}, {}).reached);
  // An obstacle 0.2 m ahead inside the front box stops the robot; one to the side does not.
  g.setPath({{0.0, 0.0}, {5.0, 0.0}});
  FollowerCommand c = g.update({0.5, 0.0, 0.0}, {{0.2, 0.0}}, {});
  EXPECT_TRUE(c.blocked);
  EXPECT_EQ(c.linear, 0.0);
  c = g.update({0.5, 0.0, 0.0}, {{0.2, 1.0}}, {});
  EXPECT_FALSE(c.blocked);
  EXPECT_GT(c.linear, 0.0);
  // Another robot 0.8 m ahead (world frame) stops it too.
  c = g.update({0.5, 0.0, 0.0}, {}, {{1.3, 0.1}});
  EXPECT_TRUE(c.blocked);
  EXPECT_EQ(c.linear, 0.0);
}

namespace {

/// Laser returns (robot frame) of wall segments sampled every 2 cm, seen from `pose` over the
/// front half-plane of a laser `laser_x` m ahead of base_link (the LMS200's 180 deg).
std::vector<Point2D> wallReturns(const Pose2D& pose,
                                 const std::vector<std::pair<Point2D, Point2D>>& walls,
                                 double laser_x) {
  std::vector<Point2D> out;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const auto& w : walls) {
    const double len = distance(w.first, w.second);
    const int n = std::max(1, static_cast<int>(len / 0.02));
    for (int i = 0; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      const double wx = w.first.x + f * (w.second.x - w.first.x) - pose.x;
      const double wy = w.first.y + f * (w.second.y - w.first.y) - pose.y;
      const Point2D r{c * wx + s * wy, -s * wx + c * wy};
      if (r.x > laser_x && std::hypot(r.x, r.y) < 8.0) out.push_back(r);
    }
  }
  return out;
}

FollowerParams odeteMaster(bool escape) {
  FollowerParams p;  // master_explorer.yaml
  p.max_linear = 0.3;
  p.lookahead = 0.6;
  p.goal_tolerance = 0.3;
  p.obstacle_stop = 0.55;
  p.front_half_width = 0.40;
  if (escape) {
    p.body_radius = 0.40;  // URDF collision cylinder
    p.body_offset = 0.05;
  }
  return p;
}

/// Drives `follower` from `pose` for at most `seconds`; returns the closest any wall return came
/// to the body disc's centre and counts the steps that were blocked.
double drive(PathFollower* follower, Pose2D* pose,
             const std::vector<std::pair<Point2D, Point2D>>& walls, double seconds,
             int* blocked_steps) {
  double closest = 1e9;
  *blocked_steps = 0;
  for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
    const auto returns = wallReturns(*pose, walls, 0.0);
    const FollowerCommand cmd = follower->update(*pose, returns, {});
    if (cmd.reached) break;
    *blocked_steps += cmd.blocked ? 1 : 0;
    pose->theta = normalizeAngle(pose->theta + cmd.angular * 0.1);
    pose->x += cmd.linear * std::cos(pose->theta) * 0.1;
    pose->y += cmd.linear * std::sin(pose->theta) * 0.1;
    for (const auto& o : wallReturns(*pose, walls, -1e9))
      closest = std::min(closest, std::hypot(o.x - 0.05, o.y));
  }
  return closest;
}

}  // namespace

TEST(PathFollower, DoorwayEnteredOffCentreIsPassedOnAFreeArc) {
  // A wall at y = 2.0 with a 1.0 m doorway (x 1.5 .. 2.5); the robot comes from (1.0, 0.2) on a
  // path that runs to the door 0.2 m off its centre line (a cell path on a 0.2 m grid) and on to
  // (2.2, 4.0). Stopping for the jamb in the front box only, the robot waits there for good
  // (the master failed "blocked" 50 times in a row at such a door, 800 s); with the escape
  // arcs it passes with the body clear of the jambs.
  const std::vector<std::pair<Point2D, Point2D>> walls{{{-2.0, 2.0}, {1.5, 2.0}},
                                                       {{2.5, 2.0}, {6.0, 2.0}}};
  const std::vector<Point2D> path{{1.0, 0.2}, {1.8, 1.5}, {1.8, 2.6}, {2.2, 4.0}};
  for (bool escape : {false, true}) {
    PathFollower f(odeteMaster(escape));
    f.setPath(path);
    Pose2D pose{1.0, 0.2, 0.9};
    int blocked = 0;
    const double closest = drive(&f, &pose, walls, 60.0, &blocked);
    if (!escape) {
      EXPECT_LT(pose.y, 2.0) << "without escape arcs the robot does not pass";
      EXPECT_GT(blocked, 300);
    } else {
      EXPECT_GT(pose.y, 3.5) << pose.x << ", " << pose.y;
      EXPECT_GT(closest, 0.40) << "the body touched a jamb";
    }
  }
}

TEST(PathFollower, WallCornerAtTheFrontBoxEdgeIsPassedOnEscapeArcsOnly) {
  // coop_sim on willow: the masters stood 15 s at a time (299 times in one run) with a wall
  // corner at the edge of the front box (lateral 0.38-0.40 m, 0.3-0.55 m ahead) on a cell
  // path that rounds it. The end (0.52, 0.39) of a wall running up along x = 0.52; the
  // path goes on 0.58 m past it and turns left. With the front box only the robot waits for
  // good; with the body disc for the escape arcs only (body_lookahead 0: the pursuit command
  // is not checked against the disc) it rounds the corner clear of the wall.
  const std::vector<std::pair<Point2D, Point2D>> walls{{{0.52, 0.39}, {0.52, 4.0}}};
  const std::vector<Point2D> path{{0.0, 0.0}, {1.1, 0.0}, {1.1, 3.5}};
  for (bool escape : {false, true}) {
    FollowerParams p = odeteMaster(escape);
    p.body_lookahead = 0.0;
    PathFollower f(p);
    f.setPath(path);
    Pose2D pose{0.0, 0.0, 0.0};
    int blocked = 0;
    const double closest = drive(&f, &pose, walls, 60.0, &blocked);
    if (!escape) {
      EXPECT_LT(pose.y, 0.5) << "with the front box only the robot does not pass";
      EXPECT_GT(blocked, 300);
    } else {
      EXPECT_GT(pose.y, 3.0) << pose.x << ", " << pose.y;
      EXPECT_GT(closest, 0.40) << "the body touched the wall";
    }
  }
}

TEST(PathFollower, WallAcrossThePathStaysBlocked) {
  // The path runs into a wall the grid did not hold: no arc gets nearer without touching it,
  // so the robot stops (and its supervisor reacts), it does not wander along the wall.
  const std::vector<std::pair<Point2D, Point2D>> walls{{{-3.0, 1.0}, {3.0, 1.0}}};
  PathFollower f(odeteMaster(true));
  f.setPath({{0.0, 0.0}, {0.0, 3.0}});
  Pose2D pose{0.0, 0.0, M_PI / 2};
  int blocked = 0;
  const double closest = drive(&f, &pose, walls, 20.0, &blocked);
  EXPECT_GT(blocked, 150);
  EXPECT_GT(closest, 0.40);
  EXPECT_LT(std::fabs(pose.x), 0.3);
}

TEST(PathFollower, DoorwayApproachedAtAnAngleIsPassedOnThePath) {
  // computer_center_60x20's office doors: a 0.2 m wall (y 2.85 .. 3.05) with a 1.0 m opening
  // (x 11.6 .. 12.6), 0.1 m on each side of the 0.8 m body. The cell path comes from the room
  // at 30 deg, turns up through the door half a cell (5 cm) left of its centre line and turns
  // right 0.6 m behind the wall. With the 0.6 m lookahead the pursuit turns up late, brushes
  // the left jamb and stops for it in the front box (coop_sim --model robots: masters held at
  // such doors for a minute, then the target given up); in a narrow place (narrow_clearance)
  // the follower tracks the path with a short lookahead and passes clear of both jambs.
  const std::vector<std::pair<Point2D, Point2D>> walls{
      {{5.0, 2.85}, {11.6, 2.85}},  {{11.6, 2.85}, {11.6, 3.05}}, {{5.0, 3.05}, {11.6, 3.05}},
      {{12.6, 2.85}, {18.0, 2.85}}, {{12.6, 2.85}, {12.6, 3.05}}, {{12.6, 3.05}, {18.0, 3.05}}};
  const double a = M_PI / 6;
  const Point2D start{12.05 - 2.0 / std::tan(a), 0.4};
  const std::vector<Point2D> path =
      densify({start, {12.05, 2.4}, {12.05, 3.65}, {16.0, 3.65}}, 0.1);
  for (double narrow : {0.0, 0.65}) {
    FollowerParams p = odeteMaster(false);
    p.narrow_clearance = narrow;
    PathFollower f(p);
    f.setPath(path);
    Pose2D pose{start.x, start.y, a};
    int blocked = 0;
    const double closest = drive(&f, &pose, walls, 80.0, &blocked);
    if (narrow == 0.0) {
      EXPECT_LT(closest, 0.40) << "the plain pursuit should touch a jamb (test geometry)";
      EXPECT_LT(pose.y, 3.0) << "... and stop for it";
    } else {
      EXPECT_GT(closest, 0.43) << "the body came within " << closest - 0.40 << " m of a jamb";
      EXPECT_GT(pose.x, 15.5) << pose.x << ", " << pose.y;
    }
  }
}

TEST(PathFollower, NarrowModeHoldsForTheBodyLengthAndThenEnds) {
  // Returns near the body switch the narrow mode on (speed narrow_speed); it holds for
  // narrow_hold m driven without such returns, then the full speed comes back.
  FollowerParams p = odeteMaster(false);
  p.narrow_clearance = 0.65;
  p.narrow_speed = 0.15;
  p.narrow_hold = 0.8;
  PathFollower f(p);
  f.setPath({{0.0, 0.0}, {10.0, 0.0}});
  const std::vector<Point2D> jamb{{0.3, 0.5}};
  EXPECT_NEAR(f.update({0.0, 0.0, 0.0}, jamb, {}).linear, 0.15, 1e-9);
  EXPECT_NEAR(f.update({0.5, 0.0, 0.0}, {}, {}).linear, 0.15, 1e-9);  // 0.5 m: held
  EXPECT_NEAR(f.update({0.9, 0.0, 0.0}, {}, {}).linear, 0.3, 1e-9);   // 0.9 m: over
  FollowerParams bad = p;
  bad.narrow_speed = 0.0;
  EXPECT_FALSE(followerParamsError(bad).empty());
  EXPECT_TRUE(followerParamsError(p).empty());
}

TEST(PathFollower, DoorJambBesideTheNarrowBoxStopsTheBodyARobotThereDoesNot) {
  // A slave's front box is narrow (0.25 m) so that a detour round another robot passes close;
  // a door jamb 0.32 m to the side, 0.4 m ahead, is outside it but inside the body (r 0.40).
  // With wall_half_width 0.40 the jamb stops the slave; a return at the same spot that is a
  // known robot's does not (the detour goes on); with wall_half_width 0 nothing stops it.
  FollowerParams p;
  p.max_linear = 0.4;
  p.lookahead = 0.4;
  p.obstacle_stop = 0.6;
  p.front_half_width = 0.25;
  p.wall_half_width = 0.40;
  const Pose2D pose{0.0, 0.0, 0.0};
  const std::vector<Point2D> jamb{{0.4, 0.32}};
  auto command = [&](const FollowerParams& fp, const std::vector<Point2D>& robots) {
    PathFollower f(fp);
    f.setPath({{0.0, 0.0}, {3.0, 0.0}});
    f.setKnownRobots(robots);
    return f.update(pose, jamb, {});
  };
  const auto wall = command(p, {});
  EXPECT_TRUE(wall.blocked);
  EXPECT_EQ(wall.linear, 0.0);
  const auto robot = command(p, {{0.6, 0.5}});  // the return lies on that robot's body
  EXPECT_FALSE(robot.blocked);
  EXPECT_GT(robot.linear, 0.0);
  const auto far_robot = command(p, {{3.0, 3.0}});
  EXPECT_TRUE(far_robot.blocked);
  FollowerParams off = p;
  off.wall_half_width = 0.0;
  EXPECT_FALSE(command(off, {}).blocked);
  PathFollower f(p);
  EXPECT_DOUBLE_EQ(f.frontHalfWidth(pose, {0.4, 0.1}), 0.40);
  off.wall_half_width = -0.1;
  EXPECT_FALSE(followerParamsError(off).empty());
}
