// SlaveTaskExecutor (slave_task_executor.h): scripted runs at the node's control rate (10 Hz)
// on a 12 x 6 m grid, with a unicycle robot integrated from the executor's commands, a RoSi
// stand-in answering the scan requests, and, where the team has two slaves, a Negotiator playing
// the peer. Checked: the sequence of states, acknowledgements and log lines for a task done,
// waiting for a master and replanning around it, backing off from an obstacle at the front, a
// stuck robot whose task fails and is retried (after the other tasks, on a map update, after
// retry_interval), the hand-back to a live peer and the final FAILED acknowledgement, a peer
// down and its tasks taken over, and bad inputs (NaN pose, an empty grid, an unknown task id in
// a scan result, a NaN place, a refused and an incomplete scan).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coop_mapping/allocation/slave_task_executor.h"
#include "exploration_test_util.h"

using namespace coop_mapping;
using namespace coop_mapping::allocation;
using coop_mapping::exploration::OccupancyGrid;
using coop_mapping::exploration::Point2D;
using coop_mapping::exploration::Pose2D;

namespace {

constexpr double kDt = 0.1;

/// 12 x 6 m of free cells at 0.2 m with a wall round the border; `blocked` (x0, y0, x1, y1 in
/// m) are occupied boxes.
OccupancyGrid room(const std::vector<std::vector<double>>& blocked = {}) {
  OccupancyGrid g = exploration::testing_util::uniformGrid(60, 30, 0.2, -2.0f);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 60; ++x) {
      bool occ = x == 0 || y == 0 || x == 59 || y == 29;
      const double wx = (x + 0.5) * 0.2, wy = (y + 0.5) * 0.2;
      for (const auto& b : blocked)
        if (wx >= b[0] && wx <= b[2] && wy >= b[1] && wy <= b[3]) occ = true;
      if (occ) g.setLogOdds(x, y, 2.0f);
    }
  return g;
}

ExecutorParams params(std::vector<std::string> team = {"slave1"}) {
  ExecutorParams p;
  p.self = "slave1";
  p.master = "master1";
  p.team = std::move(team);
  p.masters = {"master1", "master2"};
  p.traversability.robot_radius = 0.3;
  p.face_landmark = false;
  p.nav.budget = 120.0;
  p.negotiation.idle_handover = false;
  return p;
}

ExecTask task(uint32_t id, double x, double y, const std::string& assigned = "") {
  ExecTask t;
  t.id = id;
  t.place = {x, y};
  t.assigned_slave = assigned;
  t.detection_time = id;
  return t;
}

bool contains(const std::vector<ExecLog>& logs, const std::string& s,
              ExecLog::Level* level = nullptr) {
  for (const auto& l : logs)
    if (l.text.find(s) != std::string::npos) {
      if (level) *level = l.level;
      return true;
    }
  return false;
}

/// Index of the first log line containing `s` (or -1).
int logIndex(const std::vector<ExecLog>& logs, const std::string& s) {
  for (size_t i = 0; i < logs.size(); ++i)
    if (logs[i].text.find(s) != std::string::npos) return static_cast<int>(i);
  return -1;
}

std::string dump(const std::vector<ExecLog>& logs) {
  std::string s;
  for (const auto& l : logs)
    if (l.level != ExecLog::Level::DEBUG) s += l.text + "\n";
  return s;
}

/// The executor, a unicycle robot, a RoSi stand-in and (optionally) a peer's Negotiator.
struct Sim {
  explicit Sim(ExecutorParams p, Pose2D start = {1.0, 3.0, 0.0}) : ex(std::move(p)), pose(start) {
    states.push_back(ex.state());
  }

  SlaveTaskExecutor ex;
  Pose2D pose;
  double now = 0.0;
  double wall = 0.0;
  bool frozen = false;       ///< the wheels spin, the robot does not move
  Velocity cmd;              ///< last command (held, like the driver)
  int refuse_scans = 0;      ///< the next N scan requests are refused
  int incomplete_scans = 0;  ///< the next N accepted scans end incomplete
  double scan_time = 4.0;
  std::function<std::vector<Point2D>(const Pose2D&)> obstacles;
  std::function<void(Sim&)> each_step;
  Negotiator* peer = nullptr;

  std::vector<ExecLog> logs;
  std::vector<ExecAck> acks;
  std::vector<std::vector<Point2D>> plans;
  std::vector<ExecState> states;  ///< collapsed
  std::vector<Velocity> cmds;
  int scans_requested = 0;

  struct Scan {
    uint32_t task, id;
    double end;
    bool complete;
  };
  std::optional<Scan> scanning;
  uint32_t next_scan_id = 1;

  void drain() {
    for (;;) {
      ExecOutbox o = ex.takeOutbox();
      if (o.empty()) break;
      logs.insert(logs.end(), o.logs.begin(), o.logs.end());
      acks.insert(acks.end(), o.acks.begin(), o.acks.end());
      plans.insert(plans.end(), o.plans.begin(), o.plans.end());
      cmds.insert(cmds.end(), o.cmds.begin(), o.cmds.end());
      if (!o.cmds.empty()) cmd = o.cmds.back();
      if (states.back() != ex.state()) states.push_back(ex.state());
      for (const auto& m : o.messages)
        if (peer && m.to == peer->self()) peer->receive(m, now);
      for (const auto& r : o.scans) {
        ++scans_requested;
        if (refuse_scans > 0) {
          --refuse_scans;
          ex.scanRequestResult(now, false, 0, "scanner busy");
          continue;
        }
        const bool complete = incomplete_scans <= 0;
        if (!complete) --incomplete_scans;
        scanning = Scan{r.task, next_scan_id, now + scan_time, complete};
        ex.scanRequestResult(now, true, next_scan_id++, "");
      }
    }
    if (states.back() != ex.state()) states.push_back(ex.state());
  }

  void step() {
    if (each_step) each_step(*this);
    if (peer) {
      peer->setPosition({10.0, 3.0});
      ex.robotPosition(peer->self(), {10.0, 3.0}, now);
      peer->setPeerPosition("slave1", {pose.x, pose.y});
      for (const auto& m : peer->poll(now))
        if (m.to == "slave1") ex.negotiation(m, now);
    }
    if (scanning && now >= scanning->end) {
      const Scan s = *scanning;
      scanning.reset();
      if (!s.complete)
        ex.scanStatus(now, s.task, s.id, false, "lines missing");
      else if (ex.scanResult(s.task, now))
        ex.scanSent(now);
      drain();
    }
    ex.tick(now, pose, obstacles ? obstacles(pose) : std::vector<Point2D>{});
    drain();
    if (!frozen) {
      pose.x += cmd.linear * std::cos(pose.theta) * kDt;
      pose.y += cmd.linear * std::sin(pose.theta) * kDt;
      pose.theta = exploration::normalizeAngle(pose.theta + cmd.angular * kDt);
    }
    now += kDt;
    wall += kDt;
  }

  /// Steps until `done` holds or `max_s` simulated seconds passed; true if it held.
  bool runUntil(const std::function<bool()>& done, double max_s) {
    const double end = now + max_s;
    while (now < end) {
      step();
      if (done()) return true;
    }
    return false;
  }
  bool runUntilLog(const std::string& s, double max_s) {
    return runUntil([&] { return contains(logs, s); }, max_s);
  }
  bool runUntilDone(double max_s) {
    return runUntil([&] { return ex.state() == ExecState::DONE; }, max_s);
  }
};

}  // namespace

TEST(SlaveTaskExecutor, DoesATaskAndAcknowledgesItDone) {
  Sim sim(params());
  sim.ex.setGrid(room());
  sim.ex.command("master1", {task(7, 6.0, 4.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  EXPECT_EQ(sim.states,
            (std::vector<ExecState>{ExecState::IDLE, ExecState::NAVIGATING, ExecState::SCANNING,
                                    ExecState::IDLE, ExecState::DONE}));
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_EQ(sim.acks[0].task, 7u);
  EXPECT_TRUE(sim.acks[0].done);
  EXPECT_EQ(sim.acks[0].to, "master1");
  EXPECT_NEAR(std::hypot(sim.pose.x - 6.0, sim.pose.y - 4.0), 0.0, 0.3);
  EXPECT_EQ(sim.scans_requested, 1);
  // The log lines the rostests and readers rely on, in order.
  const int a = logIndex(sim.logs, "slave_agent slave1: command from master1 with 1 tasks");
  const int b = logIndex(sim.logs, "distributed strategy, 1 tasks in the list, 1 mine");
  const int c = logIndex(sim.logs, "task 7 at (6.00, 4.00)");
  const int d = logIndex(sim.logs, "task 7 done (1 so far)");
  const int e = logIndex(sim.logs, "no task left (1 done)");
  EXPECT_TRUE(a >= 0 && a < b && b < c && c < d && d < e) << dump(sim.logs);
  const ExecStatus st = sim.ex.status();
  EXPECT_EQ(st.tasks_done, 1u);
  EXPECT_EQ(st.tasks_total, 1u);
  EXPECT_EQ(st.detail, "done; handed over 0, received 0, retries 0");
  ASSERT_FALSE(sim.plans.empty());
}

// A master's laser saw the slave standing at its start: its body outline is in the grid the
// master sends. With the slave's robot_radius 0.65 the outline's inflation encloses the start;
// the slave's own footprint (footprint_radius 0.5) is no obstacle for it, so it leaves. With
// footprint_radius 0 it is boxed in ("no path"), as slave2 was in scenario_kill_slave.
TEST(SlaveTaskExecutor, OwnBodyInTheMastersGridDoesNotBoxTheSlaveIn) {
  OccupancyGrid g = room();
  const Pose2D start{2.1, 3.1, 0.0};
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const double r = std::hypot((x + 0.5) * 0.2 - start.x, (y + 0.5) * 0.2 - start.y);
      if (r >= 0.25 && r <= 0.45) g.setLogOdds(x, y, 2.0f);  // closed at 0.2 m cells
    }
  for (const double footprint : {0.0, 0.5}) {
    ExecutorParams p = params();
    p.traversability.robot_radius = 0.65;
    p.traversability.footprint_radius = footprint;
    p.max_task_attempts = 1;
    Sim sim(p, start);
    sim.ex.setGrid(g);
    sim.ex.command("master1", {task(3, 8.0, 3.0)}, sim.now);
    if (footprint > 0.0) {
      ASSERT_TRUE(sim.runUntilLog("task 3 done", 90.0)) << dump(sim.logs);
      EXPECT_NEAR(std::hypot(sim.pose.x - 8.0, sim.pose.y - 3.0), 0.0, 0.5);
    } else {
      ASSERT_TRUE(sim.runUntilLog("task 3 failed for good", 30.0)) << dump(sim.logs);
      EXPECT_TRUE(contains(sim.logs, "no path")) << dump(sim.logs);
    }
  }
}

TEST(SlaveTaskExecutor, WaitsForAMasterOnThePathThenReplansAroundIt) {
  Sim sim(params());
  sim.ex.setGrid(room());
  // master1 (priority over every slave) parked on the straight line to the place; it drives
  // off to a corner once the slave has replanned around it. (Facing a robot parked within
  // robot_stop the follower stops turning as well, so the detour alone does not get the
  // slave past it: the same as SlaveAgent before.)
  sim.each_step = [](Sim& s) {
    const bool replanned = contains(s.logs, "by a robot");
    s.ex.robotPosition("master1", replanned ? Point2{11.0, 5.5} : Point2{4.0, 3.0}, s.now);
  };
  sim.ex.command("master1", {task(1, 8.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilDone(120.0)) << dump(sim.logs);
  ExecLog::Level level;
  ASSERT_TRUE(contains(sim.logs, "by a robot (front 1000000000.00 m); replanning around the robots",
                       &level))
      << dump(sim.logs);
  EXPECT_EQ(level, ExecLog::Level::INFO);
  EXPECT_LT(logIndex(sim.logs, "task 1 at"), logIndex(sim.logs, "by a robot"));
  EXPECT_LT(logIndex(sim.logs, "by a robot"), logIndex(sim.logs, "task 1 done"));
  EXPECT_FALSE(contains(sim.logs, "no progress")) << dump(sim.logs);  // waiting is not stuck
  EXPECT_GE(sim.plans.size(), 2u);  // the first path and the one around the master
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_TRUE(sim.acks[0].done);
}

TEST(SlaveTaskExecutor, ObstacleAtTheFrontBacksOffThenReplans) {
  Sim sim(params());
  sim.ex.setGrid(room());
  // A box the grid does not have at x = 4 m, until the robot has backed off from it once.
  bool box = true;
  sim.obstacles = [&box](const Pose2D& p) {
    std::vector<Point2D> out;
    if (!box) return out;
    for (double y = 2.5; y <= 3.5; y += 0.05) {
      const double dx = 4.0 - p.x, dy = y - p.y;
      const double c = std::cos(p.theta), s = std::sin(p.theta);
      out.push_back({c * dx + s * dy, -s * dx + c * dy});
    }
    return out;
  };
  sim.ex.command("master1", {task(1, 8.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilLog("by an obstacle", 60.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "reversing, then replanning around the robots"));
  const size_t plans_before = sim.plans.size();
  const size_t cmds_before = sim.cmds.size();
  const double x_before = sim.pose.x;
  // The next 2 s: reversing at 0.1 m/s; then a replan.
  sim.runUntil([&] { return sim.plans.size() > plans_before; }, 3.0);
  ASSERT_GT(sim.plans.size(), plans_before);
  int reversing = 0;
  for (size_t i = cmds_before; i < sim.cmds.size(); ++i)
    if (sim.cmds[i].linear == -0.1) ++reversing;
  EXPECT_NEAR(reversing * kDt, 2.0, 0.15);
  EXPECT_LT(sim.pose.x, x_before - 0.15);
  box = false;  // moved away
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_TRUE(sim.acks[0].done);
}

// A master parked on its last task place (its body in the laser, not in the grid): the slave
// is blocked about a metre short of the place and scans from there instead of backing off
// and replanning round it until the task's time is up (scenario_kill_master1: 151 back-offs,
// the run timed out).
TEST(SlaveTaskExecutor, BlockedNearThePlaceScansFromWhereItStands) {
  Sim sim(params());
  sim.ex.setGrid(room());
  sim.obstacles = [](const Pose2D& p) {
    std::vector<Point2D> out;
    for (double a = 0.0; a < 2.0 * M_PI; a += 0.1) {
      const double dx = 8.0 + 0.4 * std::cos(a) - p.x, dy = 3.0 + 0.4 * std::sin(a) - p.y;
      const double c = std::cos(p.theta), s = std::sin(p.theta);
      out.push_back({c * dx + s * dy, -s * dx + c * dy});
    }
    return out;
  };
  sim.ex.command("master1", {task(5, 8.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilDone(90.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "task 5: blocked")) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "scanning from here")) << dump(sim.logs);
  EXPECT_FALSE(contains(sim.logs, "reversing")) << dump(sim.logs);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_TRUE(sim.acks[0].done);
  const double d = std::hypot(sim.pose.x - 8.0, sim.pose.y - 3.0);
  EXPECT_GT(d, 0.5);
  EXPECT_LE(d, 2.0);
  // With the rule off (0 m) the same place is never reached: back-offs until the budget.
  ExecutorParams off = params();
  off.scan_if_blocked_within = 0.0;
  off.nav.budget = 40.0;
  off.max_task_attempts = 1;
  Sim sim2(off);
  sim2.ex.setGrid(room());
  sim2.obstacles = sim.obstacles;
  sim2.ex.command("master1", {task(5, 8.0, 3.0)}, sim2.now);
  ASSERT_TRUE(sim2.runUntilLog("failed for good", 90.0)) << dump(sim2.logs);
  EXPECT_TRUE(contains(sim2.logs, "reversing")) << dump(sim2.logs);
}

TEST(SlaveTaskExecutor, StuckTaskFailsAndIsRetriedAfterTheOtherTasksAndRetryInterval) {
  ExecutorParams p = params();
  p.nav.budget = 20.0;  // task_timeout
  p.retry_interval = 30.0;
  Sim sim(p);
  sim.ex.setGrid(room());
  sim.frozen = true;  // wheels slip: no progress
  // Task 1 is nearer: first on the route.
  sim.ex.command("master1", {task(1, 3.0, 3.0), task(2, 8.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilLog("task 1 failed: navigation timeout", 60.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs,
                       "no progress for 6.1 s at (1.00, 3.00); reversing, then "
                       "replanning"))
      << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs,
                       "task 1 failed: navigation timeout (attempt 1 of 3); retrying it "
                       "after the other tasks, on a map update or after 30 s"));
  EXPECT_LT(logIndex(sim.logs, "no progress"), logIndex(sim.logs, "task 1 failed"));
  EXPECT_TRUE(sim.acks.empty());  // not final: no acknowledgement
  sim.frozen = false;
  // The other task first, then waiting for retry_interval (no new grid), then the retry.
  ASSERT_TRUE(sim.runUntilLog("task 2 done", 60.0)) << dump(sim.logs);
  EXPECT_LT(logIndex(sim.logs, "task 1 failed"), logIndex(sim.logs, "task 2 at"));
  sim.step();
  sim.step();
  EXPECT_EQ(sim.ex.state(), ExecState::IDLE);
  EXPECT_NE(sim.ex.status().detail.find("waiting to retry task 1 (navigation timeout)"),
            std::string::npos)
      << sim.ex.status().detail;
  const double failed_at = sim.now;
  ASSERT_TRUE(sim.runUntilLog("retrying task 1", 60.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs,
                       "retrying task 1 (attempt 2 of 3, goal within 2.0 m; last "
                       "failure: navigation timeout; retry_interval passed)"));
  EXPECT_GT(sim.now - failed_at, 5.0);
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "task 1 done at attempt 2 (2 so far)"));
  ASSERT_EQ(sim.acks.size(), 2u);
  EXPECT_TRUE(sim.acks[0].done && sim.acks[1].done);
  EXPECT_EQ(sim.ex.status().detail, "done; handed over 0, received 0, retries 1");
}

TEST(SlaveTaskExecutor, EmptyGridFailsThenRetriedOnAMapUpdate) {
  Sim sim(params());
  // A grid with no known cell (nothing traversable): no path.
  sim.ex.setGrid(exploration::testing_util::uniformGrid(60, 30, 0.2, 0.0f));
  sim.ex.command("master1", {task(3, 6.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilLog("task 3 failed: no path (attempt 1 of 3)", 10.0)) << dump(sim.logs);
  sim.runUntil([] { return false; }, 2.0);
  EXPECT_FALSE(contains(sim.logs, "retrying task 3"));  // the same grid, retry_interval not over
  sim.ex.setGrid(room());                               // the map update
  ASSERT_TRUE(sim.runUntilLog("retrying task 3", 1.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "the map was updated since"));
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_TRUE(sim.acks[0].done);
}

TEST(SlaveTaskExecutor, MaxAttemptsHandBackToAPeerGivenBackAgainThenFailed) {
  ExecutorParams p = params({"slave1", "slave2"});
  p.goal_search = 0.4;  // attempt 3 searches 1.2 m around the place: still inside the wall
  Sim sim(p);
  NegotiationParams np = p.negotiation;
  Negotiator peer("slave2", np);
  sim.peer = &peer;
  // Task 1 lies inside a wall across the room (unreachable in every grid); task 2, slave2's,
  // on the far side.
  const std::vector<std::vector<double>> block{{4.0, 0.0, 8.0, 6.0}};
  sim.ex.setGrid(room(block));
  std::vector<ExecTask> list{task(1, 6.0, 3.0, "slave1"), task(2, 10.0, 4.0, "slave2")};
  std::vector<AllocTask> alloc;
  for (const auto& t : list) alloc.push_back({t.id, t.place, 0, t.detection_time});
  ASSERT_TRUE(
      peer.startWithList(alloc, {{"slave1", {1.0, 3.0}}, {"slave2", {10.0, 3.0}}}, {2}, sim.now));
  sim.ex.command("master1", list, sim.now);
  ASSERT_TRUE(sim.runUntilLog("centralized strategy, 2 tasks in the list, 1 mine", 5.0))
      << dump(sim.logs);
  // Three attempts, each retried on a map update.
  for (int attempt = 1; attempt <= 2; ++attempt) {
    ASSERT_TRUE(sim.runUntilLog(
        "task 1 failed: no path (attempt " + std::to_string(attempt) + " of 3)", 5.0))
        << dump(sim.logs);
    sim.ex.setGrid(room(block));
  }
  ASSERT_TRUE(
      sim.runUntilLog("giving task 1 up after 3 failed attempts (no path); handed to "
                      "slave2",
                      5.0))
      << dump(sim.logs);
  EXPECT_TRUE(sim.acks.empty());
  ASSERT_TRUE(sim.runUntil([&] { return peer.owner(1) == std::string("slave2"); }, 5.0));
  // slave2 cannot do it either and gives it back.
  const auto back = peer.handBack(1, {}, sim.now);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->to, "slave1");
  ASSERT_TRUE(
      sim.runUntilLog("task 1 failed for good after 3 attempts (handed back again); no "
                      "live peer to take it: reported failed to master1",
                      5.0))
      << dump(sim.logs);
  ExecLog::Level level;
  ASSERT_TRUE(contains(sim.logs, "failed for good", &level));
  EXPECT_EQ(level, ExecLog::Level::ERROR);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_EQ(sim.acks[0].task, 1u);
  EXPECT_FALSE(sim.acks[0].done);  // FAILED
  EXPECT_EQ(sim.acks[0].to, "master1");
  EXPECT_DOUBLE_EQ(sim.acks[0].position.x, 6.0);
  // The peers hear it as finished: nobody retries it.
  ASSERT_TRUE(sim.runUntil([&] { return peer.isDone(1); }, 5.0));
  EXPECT_TRUE(sim.ex.negotiator().isDone(1));
  sim.runUntil([] { return false; }, 3.0);
  EXPECT_EQ(sim.acks.size(), 1u);
  EXPECT_NE(sim.ex.status().detail.find("task 1 failed: handed back again"), std::string::npos)
      << sim.ex.status().detail;
}

TEST(SlaveTaskExecutor, PeerDownItsTasksAreTakenOver) {
  ExecutorParams p = params({"slave1", "slave2"});
  p.down_grace = 5.0;
  Sim sim(p);
  Negotiator peer("slave2", p.negotiation);
  sim.peer = &peer;
  sim.ex.setGrid(room());
  std::vector<ExecTask> list{task(1, 3.0, 4.0, "slave1"), task(2, 9.0, 2.0, "slave2")};
  std::vector<AllocTask> alloc;
  for (const auto& t : list) alloc.push_back({t.id, t.place, 0, t.detection_time});
  ASSERT_TRUE(
      peer.startWithList(alloc, {{"slave1", {1.0, 3.0}}, {"slave2", {10.0, 3.0}}}, {2}, sim.now));
  sim.ex.command("master1", list, sim.now);
  ASSERT_TRUE(
      sim.runUntil([&] { return sim.ex.negotiator().owner(2) == std::string("slave2"); }, 5.0));
  ASSERT_TRUE(sim.runUntilLog("task 1 done", 60.0)) << dump(sim.logs);
  // slave2 dies: no more messages; the coordinator reports it down.
  sim.peer = nullptr;
  const std::vector<Liveness> report{{"master1", true}, {"slave1", true}, {"slave2", false}};
  sim.each_step = [&](Sim& s) { s.ex.teamStatus(report, s.now, s.wall); };
  ASSERT_TRUE(sim.runUntilLog("slave2 is down; taking over its open tasks", 10.0))
      << dump(sim.logs);
  const double down_at = sim.now;
  ASSERT_TRUE(sim.runUntilLog("task 2 done", 60.0)) << dump(sim.logs);
  EXPECT_LT(logIndex(sim.logs, "slave2 is down"), logIndex(sim.logs, "task 2 at"));
  EXPECT_GT(down_at, 4.9);  // down_grace
  ASSERT_EQ(sim.acks.size(), 2u);
  EXPECT_EQ(sim.acks[1].task, 2u);
  EXPECT_TRUE(sim.acks[1].done);
  ASSERT_TRUE(sim.runUntilDone(5.0)) << dump(sim.logs);  // settled: slave2 is not waited for
  // slave2 comes back: it counts as live again.
  const std::vector<Liveness> up{{"slave2", true}};
  sim.ex.teamStatus(up, sim.now, sim.wall);
  EXPECT_TRUE(contains(sim.ex.takeOutbox().logs, "slave2 is up again"));
  EXPECT_TRUE(sim.ex.negotiator().live().count("slave2"));
}

TEST(SlaveTaskExecutor, MasterDownResultsGoToTheSurvivor) {
  ExecutorParams p = params();
  Sim sim(p);
  sim.ex.teamStatus({{"master1", true}, {"master2", true}}, 0.0, 0.0);
  EXPECT_EQ(sim.ex.masterNow(), "master1");
  sim.ex.teamStatus({{"master1", false}, {"master2", true}}, 1.0, 1.0);
  EXPECT_FALSE(sim.ex.takeOutbox().relay);  // within down_grace
  sim.ex.teamStatus({{"master1", false}, {"master2", true}}, 7.0, 7.0);
  const auto out = sim.ex.takeOutbox();
  ASSERT_TRUE(out.relay);
  EXPECT_EQ(*out.relay, "master2");
  EXPECT_EQ(sim.ex.masterNow(), "master2");
  // our positions go to the survivor (it yields to us and plans scan places with them)
  sim.ex.command("master1", {task(4, 5.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntil([&] { return sim.ex.negotiator().started(); }, 10.0));
  const auto to = sim.ex.positionRecipients();
  EXPECT_NE(std::find(to.begin(), to.end(), "master2"), to.end());
  sim.ex.teamStatus({{"master1", true}, {"master2", true}}, 8.0, 8.0);
  EXPECT_TRUE(contains(sim.ex.takeOutbox().logs, "master master1 is up again; results go to it"));
  EXPECT_EQ(sim.ex.masterNow(), "master1");
}

TEST(SlaveTaskExecutor, NaNPoseIsRejectedAndNothingIsLost) {
  Sim sim(params());
  sim.ex.setGrid(room());
  sim.ex.command("master1", {task(4, 5.0, 3.0)}, sim.now);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  sim.pose = {nan, 3.0, 0.0};
  sim.runUntil([] { return false; }, 5.0);
  ExecLog::Level level;
  ASSERT_TRUE(contains(sim.logs, "non-finite pose (nan, 3.000000, 0.000000) rejected", &level))
      << dump(sim.logs);
  EXPECT_EQ(level, ExecLog::Level::ERROR);
  int errors = 0;
  for (const auto& l : sim.logs)
    if (l.level == ExecLog::Level::ERROR) ++errors;
  EXPECT_EQ(errors, 1);  // one clear line, not one per step
  EXPECT_TRUE(contains(sim.logs, "no pose yet (no odom, no tf); waiting"));
  EXPECT_FALSE(sim.ex.negotiator().started());  // the command waits
  EXPECT_TRUE(sim.cmds.empty());
  sim.pose = {1.0, 3.0, 0.0};
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_EQ(sim.acks[0].task, 4u);
  // NaN while driving: a stop, then it goes on.
  Sim sim2(params());
  sim2.ex.setGrid(room());
  sim2.ex.command("master1", {task(5, 8.0, 3.0)}, sim2.now);
  ASSERT_TRUE(sim2.runUntilLog("task 5 at", 5.0));
  sim2.runUntil([] { return false; }, 2.0);
  const Pose2D good = sim2.pose;
  sim2.pose.theta = nan;
  sim2.step();
  EXPECT_EQ(sim2.cmd.linear, 0.0);
  EXPECT_EQ(sim2.ex.state(), ExecState::NAVIGATING);
  sim2.pose = good;
  ASSERT_TRUE(sim2.runUntilDone(60.0)) << dump(sim2.logs);
  EXPECT_EQ(sim2.acks.size(), 1u);
}

TEST(SlaveTaskExecutor, BadTaskListAndUnknownScanResult) {
  Sim sim(params());
  sim.ex.setGrid(room());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExecTask done = task(9, 4.0, 4.0);
  done.state = ExecTask::State::DONE;
  sim.ex.command("master1", {task(1, nan, 2.0), done, task(2, 6.0, 2.0)}, sim.now);
  sim.drain();
  ExecLog::Level level;
  ASSERT_TRUE(contains(sim.logs, "task 1 with a non-finite place dropped", &level));
  EXPECT_EQ(level, ExecLog::Level::WARN);
  EXPECT_TRUE(contains(sim.logs, "command from master1 with 1 tasks"));
  // A scan result for a task nobody asked for: ignored, with a warning; the task goes on.
  ASSERT_TRUE(sim.runUntilLog("task 2 at", 5.0));
  EXPECT_FALSE(sim.ex.scanResult(42, sim.now));
  sim.drain();
  EXPECT_TRUE(contains(sim.logs, "scan result for task 42 not expected; ignored", &level));
  EXPECT_EQ(level, ExecLog::Level::WARN);
  ASSERT_TRUE(sim.runUntil([&] { return sim.ex.state() == ExecState::SCANNING; }, 60.0));
  EXPECT_FALSE(sim.ex.scanResult(43, sim.now));  // while scanning another one
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_EQ(sim.acks[0].task, 2u);
}

TEST(SlaveTaskExecutor, RefusedAndIncompleteScansAreAskedAgain) {
  Sim sim(params());
  sim.ex.setGrid(room());
  sim.refuse_scans = 2;
  sim.incomplete_scans = 1;
  sim.ex.command("master1", {task(1, 4.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilDone(60.0)) << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs, "rosi/scan for task 1 refused: scanner busy"));
  EXPECT_TRUE(
      contains(sim.logs, "RoSi scan 1 of task 1 incomplete (lines missing); scanning again"));
  EXPECT_EQ(sim.scans_requested, 4);  // 2 refused, 1 incomplete, 1 complete
  ASSERT_EQ(sim.acks.size(), 1u);
  EXPECT_TRUE(sim.acks[0].done);
}

TEST(SlaveTaskExecutor, IncompleteScansGiveTheAttemptUp) {
  Sim sim(params());
  sim.ex.setGrid(room());
  sim.incomplete_scans = 3;
  sim.ex.command("master1", {task(1, 4.0, 3.0)}, sim.now);
  ASSERT_TRUE(sim.runUntilLog("task 1 failed: RoSi scan incomplete (attempt 1 of 3)", 60.0))
      << dump(sim.logs);
  EXPECT_TRUE(contains(sim.logs,
                       "RoSi scan 3 of task 1 incomplete (lines missing); giving the "
                       "task up"));
  EXPECT_TRUE(sim.acks.empty());
}

TEST(SlaveTaskExecutor, CheckParamsNamesTheBadParameter) {
  EXPECT_FALSE(checkParams(params()));
  ExecutorParams p = params();
  p.nav.budget = 0.0;
  ASSERT_TRUE(checkParams(p));
  EXPECT_NE(checkParams(p)->find("~task_timeout"), std::string::npos);
  p = params();
  p.nav.stuck_time = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(checkParams(p));
  EXPECT_NE(checkParams(p)->find("~stuck_time"), std::string::npos);
  p = params();
  p.max_task_attempts = 0;
  EXPECT_NE(checkParams(p).value_or("").find("~max_task_attempts"), std::string::npos);
  p = params();
  p.variant_name = "distributd";
  EXPECT_EQ(checkParams(p).value_or(""),
            "~distributed_variant must be distributed or distributed_v1, not 'distributd'");
}

// Something the grid does not hold stands still on the path: a slave of the other team (whose
// position is not sent to this one), a dead robot, clutter. Replanning on the grid alone finds
// the same straight path, and the slave backs off from the same obstacle until the task's time
// is up (coop_sim --model robots: two slaves of different teams pushing for 2000 s); with
// replan_laser_range the replan treats what the laser sees as obstacles and goes round it.
TEST(SlaveTaskExecutor, ReplanGoesRoundWhatTheLaserSees) {
  for (double range : {0.0, 2.0}) {
    ExecutorParams p = params();
    p.replan_laser_range = range;
    p.nav.budget = 60.0;
    Sim sim(p);
    sim.ex.setGrid(room());
    // a 0.6 m square at x 4.0 .. 4.6, y 2.7 .. 3.3, its faces seen from the robot
    sim.obstacles = [](const Pose2D& r) {
      std::vector<Point2D> out;
      const double c = std::cos(r.theta), s = std::sin(r.theta);
      for (double t = 0.0; t <= 0.6 + 1e-9; t += 0.05)
        for (const Point2D& w : {Point2D{4.0, 2.7 + t}, Point2D{4.6, 2.7 + t},
                                 Point2D{4.0 + t, 2.7}, Point2D{4.0 + t, 3.3}}) {
          const double dx = w.x - r.x, dy = w.y - r.y;
          const Point2D b{c * dx + s * dy, -s * dx + c * dy};
          if (b.x > 0.0) out.push_back(b);  // the laser's front half
        }
      return out;
    };
    double closest = 1e9;
    sim.each_step = [&](Sim& s) {
      const double dx = std::max({4.0 - s.pose.x, 0.0, s.pose.x - 4.6});
      const double dy = std::max({2.7 - s.pose.y, 0.0, s.pose.y - 3.3});
      closest = std::min(closest, std::hypot(dx, dy));
    };
    sim.ex.command("master1", {task(1, 8.0, 3.0)}, sim.now);
    const bool done =
        sim.runUntil([&] { return !sim.acks.empty() || sim.ex.state() == ExecState::DONE; }, 90.0);
    if (range == 0.0) {
      EXPECT_FALSE(done && !sim.acks.empty() && sim.acks[0].done) << dump(sim.logs);
    } else {
      ASSERT_TRUE(done) << dump(sim.logs);
      ASSERT_EQ(sim.acks.size(), 1u);
      EXPECT_TRUE(sim.acks[0].done);
      EXPECT_GT(closest, 0.3);  // round it, not through it
    }
  }
  ExecutorParams bad = params();
  bad.replan_laser_range = -1.0;
  EXPECT_TRUE(checkParams(bad).has_value());
}

// Two slaves head-on in a 2.4 m corridor: with both in its middle the replan around what the
// laser sees finds no way (the other body and the walls, each inflated, close the corridor)
// and the slave backed off and drove into it again until the task's time was up (make demo:
// slave3 1400 s at one spot). Keeping right, the slave passes the other one, which keeps
// right too (here: it stands 0.3 m to its own right, the slave's left).
TEST(SlaveTaskExecutor, HeadOnInACorridorKeepsRightAndPasses) {
  const OccupancyGrid corridor = room({{0.0, 0.0, 12.0, 1.8}, {0.0, 4.2, 12.0, 6.0}});
  for (double pass : {0.0, 0.6}) {
    ExecutorParams p = params();
    p.traversability.robot_radius = 0.65;  // slave_agent.yaml
    p.nav.follower.obstacle_stop = 0.6;
    p.nav.follower.front_half_width = 0.25;
    p.replan_laser_range = 2.0;
    p.pass_offset = pass;
    p.nav.budget = 80.0;
    p.scan_if_blocked_within = 0.5;
    Sim sim(p, Pose2D{1.0, 3.0, 0.0});
    sim.ex.setGrid(corridor);
    // the other slave's box (0.7 x 0.55 m) at x 5.0 .. 5.7, y 3.025 .. 3.575
    const double x0 = 5.0, x1 = 5.7, y0 = 3.025, y1 = 3.575;
    sim.obstacles = [&](const Pose2D& r) {
      std::vector<Point2D> out;
      const double c = std::cos(r.theta), s = std::sin(r.theta);
      for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.05)
        for (const Point2D& w :
             {Point2D{x0, y0 + t * (y1 - y0)}, Point2D{x1, y0 + t * (y1 - y0)},
              Point2D{x0 + t * (x1 - x0), y0}, Point2D{x0 + t * (x1 - x0), y1}}) {
          const double dx = w.x - r.x, dy = w.y - r.y;
          const Point2D b{c * dx + s * dy, -s * dx + c * dy};
          if (b.x > 0.0) out.push_back(b);
        }
      return out;
    };
    double closest = 1e9;
    sim.each_step = [&](Sim& s) {
      const double dx = std::max({x0 - s.pose.x, 0.0, s.pose.x - x1});
      const double dy = std::max({y0 - s.pose.y, 0.0, s.pose.y - y1});
      closest = std::min(closest, std::hypot(dx, dy));
    };
    sim.ex.command("master1", {task(1, 9.0, 3.0)}, sim.now);
    const bool done = sim.runUntil([&] { return !sim.acks.empty(); }, 100.0);
    if (pass == 0.0) {
      EXPECT_FALSE(done && sim.acks[0].done) << dump(sim.logs);
    } else {
      ASSERT_TRUE(done) << dump(sim.logs);
      EXPECT_TRUE(sim.acks[0].done);
      EXPECT_TRUE(contains(sim.logs, "keeping right")) << dump(sim.logs);
      EXPECT_GT(closest, 0.4);  // the body (r 0.40) never touched the other one
    }
  }
}
