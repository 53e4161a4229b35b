// The master's exploration loop (Figs. 4.6 / 4.7, 5.2) with scripted inputs on small built
// grids: the sequence of states and outputs for sweep -> plan -> navigate -> reached -> task,
// a target taken by the peer, a region explored on the way, a blocked path, a stuck robot with
// blacklisting and forgiveness, done and resumed by a peer's edge map, a peer down (takeover),
// a slave's failed task, view planning, the centralized lists, edge maps, control gaps, and bad
// inputs (NaN pose, a scan without beams, an all-unknown grid, unknown task id). The robot
// follows the loop's velocity commands exactly (unicycle, 0.1 s steps); the grid is given as a
// whole (setGrid), so nothing but the script changes it.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coop_mapping/exploration/master_exploration_loop.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::uniformGrid;

namespace {

constexpr double kRes = 0.2;
constexpr float kOpen = -1.0f, kWall = 1.0f, kUnknown = 0.0f;

/// Sets the cells [x0, x1] x [y0, y1] to `value`.
void fill(OccupancyGrid* g, int x0, int y0, int x1, int y1, float value) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) g->setLogOdds(x, y, value);
}

/// 12 x 6 m (60 x 30 cells, unknown): a room open in cells x 5..x_open, y 5..24 with walls at
/// y 4 and 25 and x 4; open towards +x (a frontier at x_open) unless `closed`, then a wall at
/// x_open + 1. `left_open`: no wall at x 4 and open from x 1 (a second frontier there).
OccupancyGrid room(int x_open = 35, bool closed = false, bool left_open = false) {
  OccupancyGrid g = uniformGrid(60, 30, kRes, kUnknown);
  const int x0 = left_open ? 1 : 5;
  fill(&g, x0, 5, x_open, 24, kOpen);
  fill(&g, x0 - 1, 4, x_open + 1, 4, kWall);
  fill(&g, x0 - 1, 25, x_open + 1, 25, kWall);
  if (!left_open) fill(&g, 4, 4, 4, 25, kWall);
  if (closed) fill(&g, x_open + 1, 4, x_open + 1, 25, kWall);
  return g;
}

MasterLoopParams testParams(const std::string& robot = "master1") {
  MasterLoopParams p;
  p.robot = robot;
  p.grid = testing_util::gridParams(60, 30, kRes);
  p.grid_grow = false;
  p.scan_planning.enabled = false;  // a task where the master sweeps
  p.follower.max_linear = 0.3;
  p.follower.goal_tolerance = 0.3;
  p.follower.obstacle_stop = 0.55;
  p.follower.front_half_width = 0.4;
  p.planner.frontier.robot_width = 0.8;  // master_explorer's defaults
  p.planner.traversability.robot_radius = 0.4;
  p.planner.traversability.comfort_clearance = 0.8;
  p.planner.traversability.clearance_cost = 3.0;
  p.strategy.name = "frontier";
  return p;
}

/// One scripted run: the loop, the robot's pose, what came out.
struct Script {
  std::vector<LogLine> logs;
  std::vector<StateChange> changes;
  std::vector<Acknowledgement> acks;
  std::vector<TaskListOut> task_lists;
  std::vector<std::vector<Point2D>> paths;
  std::vector<EdgeMapData> edge_maps;
  int captures = 0;
  std::optional<Velocity> last_cmd;
  MasterExplorationLoop loop;
  Pose2D pose;
  double now = 100.0;
  bool move = true;  ///< false: the robot ignores the commands (stuck)

  Script(const MasterLoopParams& p, const Pose2D& start)
      : loop(p, [this](const LogLine& l) { logs.push_back(l); }), pose(start) {}

  void collect() {
    MasterOutbox o = loop.takeOutbox();
    for (auto& c : o.state_changes) changes.push_back(c);
    for (auto& a : o.acks) acks.push_back(a.first);
    for (auto& e : o.edge_maps) edge_maps.push_back(e.first);
    if (o.task_list) task_lists.push_back(*o.task_list);
    if (o.path) paths.push_back(*o.path);
    captures += o.stereo_captures;
    last_cmd = o.cmd;
    if (move && o.cmd) {
      pose.theta = normalizeAngle(pose.theta + o.cmd->angular * 0.1);
      pose.x += o.cmd->linear * std::cos(pose.theta) * 0.1;
      pose.y += o.cmd->linear * std::sin(pose.theta) * 0.1;
    }
  }
  void step() {
    now += 0.1;
    loop.tick(now, pose);
    collect();
  }
  /// Steps until `done()` holds (true) or `seconds` of script time passed (false).
  bool until(const std::function<bool()>& done, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 10.0); ++i) {
      step();
      if (done()) return true;
    }
    return false;
  }
  bool untilState(MasterState s, double seconds) {
    return until([&] { return loop.state() == s; }, seconds);
  }
  /// "sweeping", "planning: why", ... of every change so far.
  std::vector<std::string> states() const {
    std::vector<std::string> out;
    for (const auto& c : changes)
      out.push_back(std::string(masterStateName(c.to)) + (c.reason.empty() ? "" : ": " + c.reason));
    return out;
  }
  int logged(const std::string& part) const {
    int n = 0;
    for (const auto& l : logs) n += l.text.find(part) != std::string::npos;
    return n;
  }
};

bool startsWith(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

}  // namespace

TEST(MasterExplorationLoop, SweepPlanNavigateReachRecordsTasks) {
  Script run(testParams(), Pose2D{2.0, 3.0, 0.0});
  // no map yet: nothing happens, no command
  for (int i = 0; i < 5; ++i) run.step();
  EXPECT_EQ(run.loop.state(), MasterState::WAIT_INPUT);
  EXPECT_FALSE(run.last_cmd.has_value());
  ASSERT_TRUE(run.loop.setGrid(room()));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  // the 360 deg sweep turned the robot in place with 4 stereo captures, then the plan
  EXPECT_EQ(run.captures, 4);
  EXPECT_NEAR(run.pose.x, 2.0, 1e-9);
  const auto s = run.states();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0], "sweeping: step 0");
  EXPECT_EQ(s[1], "planning");
  EXPECT_TRUE(startsWith(s[2], "navigating: target (")) << s[2];
  // the task of the first sweep, sent to nobody (no slaves) but listed
  ASSERT_EQ(run.loop.tasks().size(), 1u);
  EXPECT_NEAR(run.loop.tasks()[0].place.x, 2.0, 1e-9);
  EXPECT_EQ(run.loop.tasks()[0].master, "master1");
  // acknowledgement of the target (Fig. 4.7), a path to it
  ASSERT_FALSE(run.acks.empty());
  EXPECT_FALSE(run.acks.back().release);
  EXPECT_NEAR(run.acks.back().target.x, run.loop.target().x, 1e-9);
  ASSERT_EQ(run.paths.size(), 1u);
  EXPECT_GT(run.loop.target().x, 6.0);  // the frontier at x = 7.2 m
  // drive there: reached -> the next sweep (step 1) -> its task 5 m from the first
  ASSERT_TRUE(run.until([&] { return run.changes.size() > 3; }, 60.0));
  EXPECT_EQ(run.states()[3], "sweeping: step 1");
  EXPECT_LT(distance(Point2D{run.pose.x, run.pose.y}, run.loop.target()), 0.35);
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  ASSERT_EQ(run.loop.tasks().size(), 2u);
  EXPECT_EQ(run.loop.tasks()[1].id, 2u);
  EXPECT_EQ(run.loop.tasks()[1].group, 1u);  // the exploration step of detection
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_EQ(run.task_lists.size(), 1u);
  EXPECT_EQ(run.task_lists[0].tasks.size(), 2u);
  EXPECT_EQ(run.loop.step(), 2);
}

TEST(MasterExplorationLoop, TargetTakenByThePeerReplansElsewhere) {
  MasterLoopParams p = testParams("master2");
  p.peers = {"master1"};
  Script run(p, Pose2D{4.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room(55, false, true)));  // frontiers at x 0.2 and x 11
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  const Point2D first = run.loop.target();
  EXPECT_LT(first.x, 2.0);  // the nearer one
  // master1 acknowledges a target next to ours: the larger name yields
  Acknowledgement a;
  a.stamp = run.now;
  a.target = Point2D{first.x + 0.5, first.y};
  run.loop.onPeerAcknowledgement("master1", a, run.now);
  run.collect();
  EXPECT_EQ(run.loop.state(), MasterState::PLANNING);
  EXPECT_EQ(run.states().back(), "planning: target taken by master1");
  ASSERT_TRUE(run.last_cmd.has_value());
  EXPECT_EQ(run.last_cmd->linear, 0.0);  // stopped
  EXPECT_EQ(run.logged("master1 acknowledged a target"), 1);
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 2.0));
  EXPECT_GT(run.loop.target().x, 9.0);  // the other frontier, outside the reserved range
  // an older acknowledgement (re-ordered by the responder) changes nothing
  Acknowledgement old = a;
  old.stamp = a.stamp - 5.0;
  old.target = Point2D{11.0, 3.0};
  run.loop.onPeerAcknowledgement("master1", old, run.now);
  run.collect();
  EXPECT_EQ(run.logged("stale acknowledgement from master1 ignored"), 1);
  EXPECT_EQ(run.loop.state(), MasterState::NAVIGATING);
  // a robot that is no peer is not listened to
  run.loop.onPeerAcknowledgement("master9", old, run.now);
  run.collect();
  EXPECT_EQ(run.loop.state(), MasterState::NAVIGATING);
}

TEST(MasterExplorationLoop, RegionExploredOnTheWayReplans) {
  Script run(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room(35)));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  const Point2D first = run.loop.target();
  run.step();
  // the region around the target is seen on the way (the open room reaches x 10 m now)
  ASSERT_TRUE(run.loop.setGrid(room(50)));
  ASSERT_TRUE(run.untilState(MasterState::PLANNING, 1.5));
  EXPECT_EQ(run.states().back(), "planning: target region explored on the way");
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 1.0));
  EXPECT_GT(run.loop.target().x, first.x + 2.0);
  EXPECT_FALSE(run.loop.planner().isBlacklisted(first));  // no failure
}

TEST(MasterExplorationLoop, PathBlockedAgainAndAgainBlacklistsTheTarget) {
  MasterLoopParams p = testParams();
  p.nav.max_blocked_replans = 3;
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  OccupancyGrid g = room(35);
  ASSERT_TRUE(run.loop.setGrid(g));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  std::vector<Point2D> blocked;
  for (int k = 0; k < 3; ++k) {
    // a new obstacle next to the end of the path
    blocked.push_back(run.loop.target());
    const Cell c = g.worldToCell(run.paths.back().back());
    g.setLogOdds(c.x + 1, c.y, kWall);
    ASSERT_TRUE(run.loop.setGrid(g));
    ASSERT_TRUE(run.untilState(MasterState::PLANNING, 1.5)) << k;
    if (k < 2) {
      EXPECT_EQ(run.states().back(), "planning: path blocked by a new obstacle");
      ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 1.0)) << k;
    }
  }
  EXPECT_EQ(run.states().back(), "planning: path blocked 3 times since the last target reached");
  EXPECT_EQ(run.logged("failed (path blocked 3 times since the last target reached): blacklisted"),
            1);
  EXPECT_TRUE(run.loop.planner().isBlacklisted(blocked.back()));
  // the next plan goes elsewhere on the frontier (not to the blacklisted target)
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 1.0));
  EXPECT_GT(distance(run.loop.target(), blocked.back()), p.planner.blacklist_radius);
}

TEST(MasterExplorationLoop, TargetsBlockedInTurnAreEachGivenUp) {
  // Two frontiers (x 0.2 m and x 7 m); whichever side the master drives to gets a wall across
  // the room and the other side's wall clears (a wall seen, then cleared by rays through it:
  // willow in coop_sim drove between such targets for 10,000 s). Without a memory per target
  // the count of blocked replans starts again at every change of side and nothing is given up.
  MasterLoopParams p = testParams();
  p.nav.max_blocked_replans = 3;
  Script run(p, Pose2D{3.6, 3.0, 0.0});
  const OccupancyGrid open = room(35, false, true);
  ASSERT_TRUE(run.loop.setGrid(open));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  int flips = 0;
  while (run.loop.planner().blacklist().empty() && flips < 12) {
    OccupancyGrid g = open;
    const int wall_x = run.loop.target().x > run.pose.x ? 28 : 8;  // across the way there
    fill(&g, wall_x, 5, wall_x, 24, kWall);
    ASSERT_TRUE(run.loop.setGrid(g));
    ++flips;
    ASSERT_TRUE(run.untilState(MasterState::PLANNING, 1.5)) << flips;
    if (!run.loop.planner().blacklist().empty()) break;
    EXPECT_EQ(run.states().back(), "planning: path blocked by a new obstacle");
    ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 1.0)) << flips;
  }
  // A1 B1 A2 B2 A3: the first side is given up at its third blocked path
  EXPECT_EQ(flips, 5);
  EXPECT_EQ(run.logged("failed (path blocked 3 times since the last target reached): blacklisted"),
            1);
}

TEST(MasterExplorationLoop, StuckRobotBacksOffBlacklistsAndIsForgivenBeforeDone) {
  MasterLoopParams p = testParams();
  p.blacklist_retries = 1;
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  OccupancyGrid g = room(35);
  fill(&g, 30, 5, 35, 9, kWall);  // one frontier region only: x 7 m, y 2..4.8 m
  fill(&g, 30, 20, 35, 24, kWall);
  ASSERT_TRUE(run.loop.setGrid(g));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  const Point2D target = run.loop.target();
  run.move = false;  // the wheels do not turn
  ASSERT_TRUE(run.untilState(MasterState::PLANNING, 25.0));
  EXPECT_EQ(run.states().back(), "planning: stuck");
  EXPECT_EQ(run.logged("stuck: no 0.3 m in "), 1);
  EXPECT_EQ(run.logged("failed (stuck): next best target"), 1);
  // back-off: 2 s backwards, then the same target again (one failure is not a blacklisting)
  run.step();
  ASSERT_TRUE(run.last_cmd.has_value());
  EXPECT_LT(run.last_cmd->linear, 0.0);
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 3.0));
  EXPECT_LT(distance(run.loop.target(), target), 0.6);
  // stuck again: blacklisted; nothing else is left, so the blacklist is forgiven once
  ASSERT_TRUE(run.untilState(MasterState::PLANNING, 25.0));
  EXPECT_EQ(run.logged("failed (stuck): blacklisted"), 1);
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 3.0));
  EXPECT_EQ(run.logged("blacklisted targets: trying them again (1 of 1)"), 1);
  // twice more stuck: blacklisted again, no retry left: done, and it says what is left
  ASSERT_TRUE(run.untilState(MasterState::DONE, 60.0));
  EXPECT_EQ(run.logged("failed (stuck): blacklisted"), 2);
  EXPECT_TRUE(startsWith(run.states().back(), "done: no reachable frontier: "))
      << run.states().back();
  EXPECT_EQ(run.logged("exploration done"), 1);
  EXPECT_EQ(run.last_cmd->linear, 0.0);
  // the acknowledgement refresh tells the peers that we hold no target
  run.loop.onPositionTimer(run.now + p.ack_refresh);
  run.collect();
  ASSERT_FALSE(run.acks.empty());
  EXPECT_TRUE(run.acks.back().release);
}

TEST(MasterExplorationLoop, DoneWithoutFrontierAndResumedByAPeersEdgeMap) {
  MasterLoopParams p = testParams();
  p.peers = {"master2"};
  Script run(p, Pose2D{4.0, 3.0, 0.0});
  OccupancyGrid g = room(35, true);  // closed: wall at x 36
  fill(&g, 36, 10, 36, 19, 0.3f);    // a door, weakly occupied (closed when seen)
  ASSERT_TRUE(run.loop.setGrid(g));
  ASSERT_TRUE(run.untilState(MasterState::DONE, 20.0));
  EXPECT_EQ(run.logged("no reachable frontier left after 0 steps: exploration done"), 1);
  // done is checked again every 10 s and stays done
  ASSERT_FALSE(run.untilState(MasterState::NAVIGATING, 12.0));
  // master2 stands outside the door and sees through it (edge map: free ray ends only)
  EdgeMapData e;
  e.scan_pose = Pose2D{8.1, 3.0, M_PI};
  for (int y = 5; y <= 24; ++y) e.free_ends.push_back(Point2D{6.1, y * kRes + 0.1});
  for (int y = 8; y <= 21; ++y) e.free_ends.push_back(Point2D{9.9, y * kRes + 0.1});
  run.loop.onPeerEdgeMap("master2", e);
  run.loop.onPeerEdgeMap("nobody", e);  // not a peer: ignored
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 11.0));
  EXPECT_GT(run.loop.target().x, 7.2);  // beyond the door
  EXPECT_EQ(run.changes.back().from, MasterState::DONE);
}

TEST(MasterExplorationLoop, PeerDownTakesOverItsShareAndSlaves) {
  MasterLoopParams p = testParams();
  p.peers = {"master2"};
  p.slaves = {"slave1"};
  p.peer_slaves = {{"master2", {"slave2"}}};
  Script run(p, Pose2D{4.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room(35, true)));
  ASSERT_TRUE(run.untilState(MasterState::DONE, 20.0));
  // a peer that was never up is not "down" (it has not started yet)
  run.loop.onTeamStatus({{"master2", false}}, run.now);
  run.collect();
  EXPECT_EQ(run.loop.state(), MasterState::DONE);
  EXPECT_EQ(run.loop.slaves().size(), 1u);
  run.loop.onTeamStatus({{"master2", true}, {"slave2", true}}, run.now);
  run.loop.onTeamStatus({{"master2", false}}, run.now);
  run.collect();
  EXPECT_EQ(run.logged("coordinator declared master2 down: taking over its share and slaves"), 1);
  EXPECT_EQ(run.states().back(), "planning: master2 down");
  EXPECT_FALSE(run.loop.peerUp("master2"));
  ASSERT_EQ(run.loop.slaves().size(), 2u);
  EXPECT_EQ(run.loop.slaves()[1], "slave2");
  // the task lists go to both slaves now
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_EQ(run.task_lists.size(), 1u);
  ASSERT_EQ(run.task_lists[0].commands.size(), 2u);
  EXPECT_EQ(run.task_lists[0].commands[1].slave, "slave2");
  EXPECT_EQ(run.task_lists[0].commands[1].tasks.size(), 1u);
  // messages go to the peers that are up: none now
  run.loop.onPositionTimer(run.now + 20.0);
  const MasterOutbox o = run.loop.takeOutbox();
  ASSERT_EQ(o.acks.size(), 1u);
  EXPECT_TRUE(o.acks[0].second.empty());
  ASSERT_TRUE(run.untilState(MasterState::DONE, 1.0));  // nothing left here either
  run.loop.onTeamStatus({{"master2", true}}, run.now);
  EXPECT_EQ(run.logged("master2 is up again"), 1);
}

TEST(MasterExplorationLoop, SlaveFailedTaskIsMarkedAndListedUnknownIdsIgnored) {
  MasterLoopParams p = testParams();
  p.slaves = {"slave1"};
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room()));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_EQ(run.task_lists.size(), 1u);
  ASSERT_EQ(run.task_lists[0].commands.size(), 1u);
  EXPECT_EQ(run.task_lists[0].commands[0].tasks.size(), 1u);
  const uint32_t id = run.loop.tasks()[0].id;
  ScanTask failed = run.loop.tasks()[0];
  failed.state = ScanTask::FAILED;
  ScanTask unknown = failed;
  unknown.id = 99;
  ScanTask others = failed;
  others.master = "master2";                     // another master's task with the same id
  run.loop.onSlaveReport("stranger", {failed});  // not a slave of ours
  EXPECT_EQ(run.loop.tasks()[0].state, ScanTask::OPEN);
  run.loop.onSlaveReport("slave1", {others, unknown});
  EXPECT_EQ(run.loop.tasks()[0].state, ScanTask::OPEN);
  EXPECT_EQ(run.logged("slave1 reports task 99 failed, which is not in our list: ignored"), 1);
  run.loop.onTaskTimer(run.now);
  run.collect();
  EXPECT_EQ(run.task_lists.size(), 1u);  // nothing changed, nothing sent
  run.loop.onSlaveReport("slave1", {failed});
  EXPECT_EQ(run.loop.tasks()[0].state, ScanTask::FAILED);
  EXPECT_EQ(run.logged("slave1 reports task " + std::to_string(id) +
                       " at (2.00, 3.00) failed "
                       "for good: not scanned"),
            1);
  run.loop.onSlaveReport("slave1", {failed});  // told twice: one line
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_EQ(run.task_lists.size(), 2u);
  EXPECT_EQ(run.task_lists[1].tasks[0].state, ScanTask::FAILED);
  EXPECT_EQ(run.logged("failed for good"), 1);
}

TEST(MasterExplorationLoop, BadInputsAreRejectedWithAReasonAndLoseNothing) {
  MasterLoopParams p = testParams();
  p.peers = {"master2"};
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  // a scan without beams is no map input: refused with a reason, still waiting
  run.loop.onScan(Pose2D{2.0, 3.0, 0.0}, LaserScan2D{}, Pose2D{2.0, 3.0, 0.0}, run.now);
  for (int i = 0; i < 3; ++i) run.step();
  EXPECT_EQ(run.logged("scan without beams ignored"), 1);
  EXPECT_EQ(run.loop.state(), MasterState::WAIT_INPUT);
  ASSERT_TRUE(run.loop.setGrid(room()));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  const Point2D target = run.loop.target();
  const size_t tasks = run.loop.tasks().size();
  const int step = run.loop.step();
  // a NaN pose: one warning, the robot stops, the state, target and tasks stay
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Pose2D good = run.pose;
  run.pose = Pose2D{nan, 3.0, 0.0};
  for (int i = 0; i < 3; ++i) run.step();
  EXPECT_EQ(run.logged("robot pose not finite: ignored"), 3);  // the node throttles by key
  EXPECT_EQ(run.logs.back().key, std::string("pose_nan"));
  ASSERT_TRUE(run.last_cmd.has_value());
  EXPECT_EQ(run.last_cmd->linear, 0.0);
  EXPECT_EQ(run.loop.state(), MasterState::NAVIGATING);
  EXPECT_EQ(run.loop.tasks().size(), tasks);
  EXPECT_EQ(run.loop.step(), step);
  EXPECT_NEAR(run.loop.target().x, target.x, 1e-12);
  // NaN odometry, a NaN peer position or acknowledgement target: ignored with a reason
  run.loop.onOdometry(Pose2D{nan, 0.0, 0.0}, run.now, run.now);
  EXPECT_EQ(run.logged("odometry with a non-finite pose ignored"), 1);
  run.loop.onPeerPose("master2", Pose2D{nan, nan, 0.0}, run.now);
  Acknowledgement a;
  a.stamp = run.now;
  a.target = Point2D{nan, 1.0};
  run.loop.onPeerAcknowledgement("master2", a, run.now);
  EXPECT_EQ(run.logged("position from master2 is not finite: ignored"), 2);
  // back to a valid pose: the navigation goes on to the same target
  run.pose = good;
  run.step();
  EXPECT_EQ(run.loop.state(), MasterState::NAVIGATING);
  ASSERT_TRUE(run.last_cmd.has_value());
  EXPECT_GT(run.last_cmd->linear + std::fabs(run.last_cmd->angular), 0.0);
}

// The room's only way out is a 1 m door in which our slave stands (scanning): its body is
// Occupied in the grid. It is no wall: the master plans to the frontier behind it. With
// plan_robot_free_radius 0 the frontier is "unreachable" and the master is done (coop_sim on
// willow: both masters done at 160 / 317 s, coverage 0.34, slaves in the start area's doors).
TEST(MasterExplorationLoop, ARobotInTheDoorIsNoWallForThePlan) {
  OccupancyGrid g = room(35, true);  // closed: wall at x = 36
  fill(&g, 36, 12, 36, 16, kOpen);   // the door (5 cells, 1 m)
  fill(&g, 37, 5, 40, 24, kOpen);    // open beyond, Unknown from x = 41: the frontier
  fill(&g, 37, 4, 40, 4, kWall);
  fill(&g, 37, 25, 40, 25, kWall);
  // the slave's body (r 0.40) in the door, as the master's laser put it into the grid
  const Point2D slave{36 * kRes + 0.1, 14 * kRes + 0.1};
  for (int y = 10; y <= 18; ++y)
    for (int x = 33; x <= 39; ++x)
      if (std::hypot((x + 0.5) * kRes - slave.x, (y + 0.5) * kRes - slave.y) <= 0.41)
        g.setLogOdds(x, y, kWall);
  for (double radius : {0.0, 0.5}) {
    MasterLoopParams p = testParams();
    p.slaves = {"slave1"};
    p.plan_robot_free_radius = radius;
    Script run(p, Pose2D{2.0, 3.0, 0.0});
    ASSERT_TRUE(run.loop.setGrid(g));
    run.loop.onSlavePosition("slave1", slave);
    ASSERT_TRUE(run.until(
        [&] {
          return run.loop.state() == MasterState::NAVIGATING ||
                 run.loop.state() == MasterState::DONE;
        },
        30.0));
    if (radius == 0.0) {
      EXPECT_EQ(run.loop.state(), MasterState::DONE);
    } else {
      ASSERT_EQ(run.loop.state(), MasterState::NAVIGATING);
      EXPECT_GT(run.loop.lastPlan().target.x, 36 * kRes);  // behind the door
      // and the path through the body is not "blocked by a new obstacle" at once (the check
      // sees the body as the plan did: else plan, blocked, the same plan, for ever)
      run.loop.onSlavePosition("slave1", slave);
      for (int k = 0; k < 20; ++k) run.step();
      EXPECT_EQ(run.logged("path blocked by a new obstacle"), 0);
    }
    // the map keeps the body's cells (only the plan saw them free), and the door's jambs 0.6 m
    // from the slave were walls for the plan too
    EXPECT_EQ(run.loop.grid().classify(36, 14), CellClass::OCCUPIED);
    EXPECT_EQ(run.loop.grid().classify(36, 11), CellClass::OCCUPIED);
  }
}

TEST(MasterExplorationLoop, AllUnknownGridIsDoneAtOnce) {
  Script run(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(uniformGrid(60, 30, kRes, kUnknown)));
  ASSERT_TRUE(run.untilState(MasterState::DONE, 20.0));
  EXPECT_EQ(run.loop.step(), 0);
  EXPECT_TRUE(run.loop.lastPlan().done);
}

TEST(MasterExplorationLoop, ViewPlanningPlansScanPlacesForTheSlaves) {
  MasterLoopParams p = testParams();
  p.slaves = {"slave1"};
  p.peers = {"master2"};
  p.scan_planning.enabled = true;
  p.scan_planning.min_step = 1;
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room(35)));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  EXPECT_TRUE(run.loop.tasks().empty());  // no task where the master swept: the planner's places
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_FALSE(run.loop.tasks().empty());
  EXPECT_GE(run.logged("scan place 1 at"), 1);
  EXPECT_EQ(run.logged("view plan: "), 1);
  ASSERT_EQ(run.task_lists.size(), 1u);
  EXPECT_EQ(run.task_lists[0].commands[0].tasks.size(), run.loop.tasks().size());
  // the peer learns our planned places (ID 3); within view_period nothing is planned again
  run.loop.onTaskTimer(run.now + 1.0);
  EXPECT_EQ(run.logged("view plan: "), 1);
}

// While the master explores, a scan place whose cone looks into Unknown space (here the
// room's open side) must add min_new_cells_exploring wall cells: the grid still grows there.
// Once the master is done the base minimum applies to every place.
TEST(MasterScanPlanning, ExploringNeedsTheLargerGainNearUnknownSpace) {
  ScanPlanningParams sp;
  sp.min_step = 0;
  sp.max_total = 20;
  sp.view.min_new_cells = 10;
  sp.min_new_cells_exploring = 100000;  // no place sees that much
  const OccupancyGrid g = room(35);     // open towards +x: Unknown beyond x = 7 m
  auto plan = [&](bool exploring) {
    MasterScanPlanning planning(sp, "master1", nullptr);
    std::vector<ScanTask> tasks;
    uint32_t id = 1;
    planning.update(g, {{2.0, 3.0}}, {}, {}, 1, 0.0, &tasks, &id, exploring);
    return tasks;
  };
  const auto exploring = plan(true), done = plan(false);
  EXPECT_FALSE(exploring.empty());  // the known walls, seen looking away from the open side
  for (const auto& t : exploring) EXPECT_LT(std::cos(t.place.theta), 0.8) << t.place.theta;
  bool done_faces_open_side = false;
  for (const auto& t : done) done_faces_open_side |= std::cos(t.place.theta) > 0.8;
  EXPECT_TRUE(done_faces_open_side);
  // the closed room: nothing is unsettled, exploring or not
  const OccupancyGrid closed = room(35, true);
  MasterScanPlanning a(sp, "master1", nullptr), b(sp, "master1", nullptr);
  std::vector<ScanTask> ta, tb;
  uint32_t ia = 1, ib = 1;
  a.update(closed, {{2.0, 3.0}}, {}, {}, 1, 0.0, &ta, &ia, true);
  b.update(closed, {{2.0, 3.0}}, {}, {}, 1, 0.0, &tb, &ib, false);
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta.size(), tb.size());
  sp.min_new_cells_exploring = -1;
  EXPECT_NE(validateScanPlanningParams(sp).find("view_min_new_cells_exploring"), std::string::npos);
}

TEST(MasterExplorationLoop, CentralizedStrategyAssignsEveryTaskToOneSlave) {
  MasterLoopParams p = testParams();
  p.slaves = {"slave1", "slave2"};
  p.centralized = true;
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room()));
  ASSERT_TRUE(run.until([&] { return run.loop.tasks().size() >= 2; }, 120.0));
  run.loop.onSlavePosition("slave1", Point2D{1.0, 3.0});
  run.loop.onSlavePosition("slave2", Point2D{7.0, 3.0});
  run.loop.onTaskTimer(run.now);
  run.collect();
  ASSERT_EQ(run.task_lists.size(), 1u);
  const TaskListOut& list = run.task_lists[0];
  ASSERT_EQ(list.commands.size(), 2u);
  size_t assigned = 0;
  for (const auto& c : list.commands)
    for (const auto& t : c.tasks) {
      EXPECT_EQ(t.assigned_slave, c.slave);
      EXPECT_EQ(t.state, ScanTask::ASSIGNED);
      ++assigned;
    }
  EXPECT_EQ(assigned, run.loop.tasks().size());  // each task in exactly one slave's list
  for (const auto& t : list.tasks) EXPECT_EQ(t.state, ScanTask::ASSIGNED);
}

TEST(MasterExplorationLoop, EdgeMapsOfTheSweepAndWhileDrivingGoToThePeers) {
  MasterLoopParams p = testParams();
  p.peers = {"master2"};
  Script run(p, Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room()));
  testing_util::SegmentWorld w;
  w.wall(0.8, 0.8, 12.0, 0.8);  // the room's walls, open towards +x
  w.wall(0.8, 5.0, 12.0, 5.0);
  w.wall(0.8, 0.8, 0.8, 5.0);
  run.step();
  ASSERT_EQ(run.loop.state(), MasterState::SWEEPING);
  // scans during the sweep build one edge map of the scanning position, sent when it ends
  ASSERT_TRUE(run.until(
      [&] {
        run.loop.onScan(run.pose, w.scan(run.pose, 181, M_PI, 8.0), run.pose, run.now);
        return run.loop.state() != MasterState::SWEEPING;
      },
      20.0));
  ASSERT_EQ(run.edge_maps.size(), 1u);
  EXPECT_NEAR(run.edge_maps[0].scan_pose.x, 2.0, 1e-9);
  EXPECT_GT(run.edge_maps[0].obstacles.size(), 20u);
  // driving: the latest scan's edge map at every edge-map period, nothing in between
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 1.0));
  run.loop.onEdgeMapTimer(run.now);
  run.collect();
  EXPECT_EQ(run.edge_maps.size(), 1u);  // no scan since the sweep
  run.step();
  run.loop.onScan(run.pose, w.scan(run.pose, 181, M_PI, 8.0), run.pose, run.now);
  run.loop.onEdgeMapTimer(run.now);
  run.collect();
  ASSERT_EQ(run.edge_maps.size(), 2u);
  EXPECT_NEAR(run.edge_maps[1].scan_pose.x, run.pose.x, 1e-9);
  run.loop.onEdgeMapTimer(run.now);
  run.collect();
  EXPECT_EQ(run.edge_maps.size(), 2u);  // sent once
}

TEST(MasterExplorationLoop, ControlGapsDoNotCountTowardsTheStuckTimeout) {
  Script run(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room()));
  ASSERT_TRUE(run.untilState(MasterState::NAVIGATING, 20.0));
  run.move = false;
  ASSERT_FALSE(run.untilState(MasterState::PLANNING, 12.0));
  run.now += 10.0;  // the caller did not run for 10 s of the clock
  run.step();
  EXPECT_EQ(run.logged("control loop late by 10.0 s sim (1 times, 10 s in all)"), 1);
  // 12 + 7 s commanded (< stuck_timeout 20 s) although 29 s passed on the clock
  ASSERT_FALSE(run.untilState(MasterState::PLANNING, 7.0));
  ASSERT_TRUE(run.untilState(MasterState::PLANNING, 3.0));
  EXPECT_EQ(run.states().back(), "planning: stuck");
}

TEST(MasterExplorationLoop, SweepHeldAgainstAJambTurnsBackThenEnds) {
  // The body's disc ahead of the wheel axis can hold a turn on the spot against a door jamb
  // (coop_sim --model robots: masters turning 30 s at a door until the sweep timeout). The
  // robot here ignores every command: after 2 s the sweep turns the other way, after 2 s more
  // it ends (WARN), and the master plans on; long before the 33 s timeout.
  Script run(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(run.loop.setGrid(room()));
  run.move = false;
  ASSERT_TRUE(run.untilState(MasterState::SWEEPING, 1.0));
  run.step();
  ASSERT_TRUE(run.last_cmd.has_value());
  EXPECT_GT(run.last_cmd->angular, 0.0);
  ASSERT_TRUE(run.until([&] { return run.last_cmd && run.last_cmd->angular < 0.0; }, 2.5));
  EXPECT_EQ(run.logged("turning the other way"), 1);
  EXPECT_EQ(run.loop.state(), MasterState::SWEEPING);
  ASSERT_TRUE(run.until([&] { return run.loop.state() != MasterState::SWEEPING; }, 2.5));
  EXPECT_EQ(run.logged("held both ways"), 1);
  // a starved driver (odometry heard, its stamps not advancing: no driven time) is no held
  // turn: the sweep waits for it
  Script starved(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(starved.loop.setGrid(room()));
  starved.move = false;
  ASSERT_TRUE(starved.until(
      [&] {
        starved.loop.onOdometry(starved.pose, 50.0, starved.now);
        return starved.loop.state() == MasterState::SWEEPING;
      },
      1.0));
  for (int i = 0; i < 60; ++i) {
    starved.loop.onOdometry(starved.pose, 50.0, starved.now);
    starved.step();
  }
  EXPECT_EQ(starved.loop.state(), MasterState::SWEEPING);
  EXPECT_EQ(starved.logged("turning the other way"), 0);
  // a turning robot is not held: the plain sweep of the first test turns 360 deg one way
  Script free_run(testParams(), Pose2D{2.0, 3.0, 0.0});
  ASSERT_TRUE(free_run.loop.setGrid(room()));
  ASSERT_TRUE(free_run.untilState(MasterState::NAVIGATING, 20.0));
  EXPECT_EQ(free_run.logged("turning the other way"), 0);
}

TEST(MasterExplorationLoop, DoneMasterParksAtTheWidestSpotNearby) {
  // A closed map: a 1.6 m corridor (cells y 10..17, x 5..30) into a 4.4 m hall (x 31..52,
  // y 3..24). The master ends in the corridor, where a slave could not pass it; with
  // park_radius it drives into the hall (the widest spot within 15 m of path) and parks.
  OccupancyGrid g = uniformGrid(60, 30, kRes, kWall);
  fill(&g, 5, 10, 30, 17, kOpen);
  fill(&g, 31, 3, 52, 24, kOpen);
  for (double radius : {0.0, 15.0}) {
    MasterLoopParams p = testParams();
    p.nav.park_radius = radius;
    Script run(p, Pose2D{2.4, 2.8, 0.0});
    ASSERT_TRUE(run.loop.setGrid(g));
    ASSERT_TRUE(run.untilState(MasterState::DONE, 20.0));
    if (radius == 0.0) {
      EXPECT_EQ(run.logged("making room"), 0);
      run.until([] { return false; }, 5.0);
      EXPECT_NEAR(run.pose.x, 2.4, 1e-6);
      continue;
    }
    EXPECT_EQ(run.logged("done: making room, parking at"), 1);
    ASSERT_TRUE(run.until([&] { return run.logged("parked at") > 0; }, 60.0));
    EXPECT_GT(run.pose.x, 6.6);  // in the hall (x 6.2 .. 10.6 m)
    EXPECT_GT(run.pose.y, 1.4);
    EXPECT_LT(run.pose.y, 3.6);
    EXPECT_EQ(run.loop.state(), MasterState::DONE);
    // away from its open scan place (the first sweep's, at the start)
    EXPECT_GT(std::hypot(run.pose.x - 2.4, run.pose.y - 2.8), 3.0);
    // parked: no command any more, and no second parking
    run.until([] { return false; }, 5.0);
    EXPECT_EQ(run.logged("making room"), 1);
    ASSERT_TRUE(run.last_cmd.has_value());
    EXPECT_EQ(run.last_cmd->linear, 0.0);
  }
  // a slave (scanning) in the hall: the master parks at least park_keep_away from it
  MasterLoopParams p = testParams();
  p.nav.park_radius = 15.0;
  p.slaves = {"slave1"};
  Script run(p, Pose2D{2.4, 2.8, 0.0});
  ASSERT_TRUE(run.loop.setGrid(g));
  run.loop.onSlavePosition("slave1", Point2D{8.4, 2.8});
  ASSERT_TRUE(run.untilState(MasterState::DONE, 20.0));
  run.until([&] { return run.logged("parked at") > 0; }, 60.0);
  EXPECT_GT(std::hypot(run.pose.x - 8.4, run.pose.y - 2.8), 3.0 - 0.3);
}
