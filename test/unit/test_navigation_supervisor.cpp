// NavigationSupervisor (navigation_supervisor.h): scripted control steps at 10 Hz (the nodes'
// control rate) with a unicycle robot integrated from the commands, and the sequence of events
// for arriving, waiting for a robot and replanning around it, backing off from an obstacle at
// the front, being stuck, the time budget, a blocked timeout and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "coop_mapping/navigation/navigation_supervisor.h"

using namespace coop_mapping;
using coop_mapping::exploration::Point2D;
using coop_mapping::exploration::Pose2D;
using navigation::NavEvent;
using navigation::NavigationSupervisor;
using navigation::NavStep;
using navigation::SupervisorParams;

namespace {

constexpr double kDt = 0.1;

/// The slave's parameter set (slave_agent's defaults).
SupervisorParams slaveParams() {
  SupervisorParams p;
  p.stuck_time = 6.0;
  p.replan_after = 3.0;
  p.back_off_time = 2.0;
  p.budget = 300.0;
  return p;
}

void integrate(const NavStep& s, Pose2D* pose) {
  pose->x += s.linear * std::cos(pose->theta) * kDt;
  pose->y += s.linear * std::sin(pose->theta) * kDt;
  pose->theta = exploration::normalizeAngle(pose->theta + s.angular * kDt);
}

/// Events of consecutive steps with runs collapsed ("FOLLOWING, ARRIVED").
std::vector<NavEvent> collapse(const std::vector<NavEvent>& events) {
  std::vector<NavEvent> out;
  for (NavEvent e : events)
    if (out.empty() || out.back() != e) out.push_back(e);
  return out;
}

}  // namespace

TEST(NavigationSupervisor, IdleBeforeStart) {
  NavigationSupervisor sup(slaveParams());
  const NavStep s = sup.step({0, 0, 0}, {}, {}, 0.0);
  EXPECT_EQ(s.event, NavEvent::IDLE);
  EXPECT_EQ(s.linear, 0.0);
  EXPECT_EQ(s.angular, 0.0);
}

TEST(NavigationSupervisor, ArrivesAtTheGoal) {
  NavigationSupervisor sup(slaveParams());
  Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {2, 0}, {2, 2}}, pose, 0.0);
  std::vector<NavEvent> events;
  double t = 0.0;
  for (int i = 0; i < 400; ++i, t += kDt) {
    const NavStep s = sup.step(pose, {}, {}, t);
    events.push_back(s.event);
    if (s.event == NavEvent::ARRIVED) {
      EXPECT_EQ(s.linear, 0.0);
      break;
    }
    integrate(s, &pose);
  }
  EXPECT_EQ(collapse(events), (std::vector<NavEvent>{NavEvent::FOLLOWING, NavEvent::ARRIVED}));
  EXPECT_NEAR(pose.x, 2.0, 0.3);
  EXPECT_NEAR(pose.y, 2.0, 0.3);
  // Stays arrived (the caller turns and scans there).
  EXPECT_EQ(sup.step(pose, {}, {}, t + kDt).event, NavEvent::ARRIVED);
}

TEST(NavigationSupervisor, WaitsForAHigherPriorityRobotThenReplansAroundIt) {
  NavigationSupervisor sup(slaveParams());
  int replans = 0;
  const std::vector<Point2D> detour{{0, 0}, {0, 2}, {4, 2}};
  sup.setReplanner([&](const Pose2D&) {
    ++replans;
    return std::optional<std::vector<Point2D>>(detour);
  });
  Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  const std::vector<Point2D> robot{{0.8, 0.0}};  // parked ahead on the path
  std::vector<NavEvent> events;
  double t = 0.0, replanned_at = -1.0;
  for (int i = 0; i < 60; ++i, t += kDt) {
    const NavStep s = sup.step(pose, {}, robot, t);
    events.push_back(s.event);
    if (s.event == NavEvent::REPLAN_AROUND_ROBOTS) {
      EXPECT_TRUE(s.replanned);
      EXPECT_NE(s.reason.find("by a robot"), std::string::npos) << s.reason;
      EXPECT_NE(s.reason.find("replanning around the robots"), std::string::npos);
      replanned_at = t;
      break;
    }
    EXPECT_EQ(s.event, NavEvent::BLOCKED);
    EXPECT_EQ(s.linear, 0.0);
    integrate(s, &pose);
  }
  EXPECT_EQ(collapse(events),
            (std::vector<NavEvent>{NavEvent::BLOCKED, NavEvent::REPLAN_AROUND_ROBOTS}));
  EXPECT_EQ(replans, 1);
  EXPECT_GT(replanned_at, 3.0);  // waited replan_after first
  EXPECT_LT(replanned_at, 3.3);
  ASSERT_EQ(sup.follower().path().size(), 3u);
  EXPECT_DOUBLE_EQ(sup.follower().path()[1].y, 2.0);
  // The detour leads away from the robot: the robot turns towards (0, 2) and is not stuck.
  t += kDt;
  const NavStep next = sup.step(pose, {}, robot, t);
  EXPECT_EQ(next.event, NavEvent::FOLLOWING);
  EXPECT_GT(next.angular, 0.0);
}

TEST(NavigationSupervisor, ReplanWithoutAPathKeepsTheOldOne) {
  NavigationSupervisor sup(slaveParams());
  sup.setReplanner([](const Pose2D&) { return std::optional<std::vector<Point2D>>(); });
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  NavStep s;
  for (double t = 0.0; t < 3.5; t += kDt) s = sup.step(pose, {}, {{0.8, 0.0}}, t);
  EXPECT_EQ(s.event, NavEvent::BLOCKED);  // the replan came and went; blocked again
  EXPECT_EQ(sup.follower().path().size(), 2u);
}

TEST(NavigationSupervisor, ObstacleAtTheFrontBacksOffThenReplans) {
  NavigationSupervisor sup(slaveParams());
  int replans = 0;
  sup.setReplanner([&](const Pose2D&) {
    ++replans;
    return std::optional<std::vector<Point2D>>(std::vector<Point2D>{{0, 0}, {0, 3}});
  });
  Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  std::vector<NavEvent> events;
  double t = 0.0;
  int backing_steps = 0;
  for (int i = 0; i < 80; ++i, t += kDt) {
    // A wall corner 0.2 m ahead of the start, in the front corridor.
    const std::vector<Point2D> obstacles{{0.2 - pose.x, 0.0}};
    const NavStep s = sup.step(pose, obstacles, {}, t);
    events.push_back(s.event);
    if (s.event == NavEvent::OBSTACLE_AHEAD) {
      EXPECT_NE(s.reason.find("by an obstacle"), std::string::npos) << s.reason;
      EXPECT_NE(s.reason.find("reversing, then replanning"), std::string::npos);
      EXPECT_FALSE(s.replanned);
    }
    if (s.event == NavEvent::BACKING_OFF) {
      EXPECT_DOUBLE_EQ(s.linear, -0.1);
      ++backing_steps;
    }
    if (s.replanned) break;
    integrate(s, &pose);
  }
  EXPECT_EQ(collapse(events), (std::vector<NavEvent>{NavEvent::BLOCKED, NavEvent::OBSTACLE_AHEAD,
                                                     NavEvent::BACKING_OFF, NavEvent::FOLLOWING}));
  EXPECT_EQ(replans, 1);
  EXPECT_NEAR(backing_steps * kDt, 2.0, 0.15);  // back_off_time
  EXPECT_LT(pose.x, -0.15);  // reversed ~0.2 m: the corner is behind the stop box
}

TEST(NavigationSupervisor, NoProgressIsStuckThenBacksOffAndReplans) {
  NavigationSupervisor sup(slaveParams());
  int replans = 0;
  sup.setReplanner([&](const Pose2D&) {
    ++replans;
    return std::optional<std::vector<Point2D>>(std::vector<Point2D>{{0, 0}, {4, 0}});
  });
  const Pose2D pose{0, 0, 0};  // commands motion, never moves (a body the laser misses)
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  std::vector<NavEvent> events;
  double stuck_at = -1.0;
  for (double t = 0.0; t < 9.0; t += kDt) {
    const NavStep s = sup.step(pose, {}, {}, t);
    events.push_back(s.event);
    if (s.event == NavEvent::FOLLOWING && stuck_at < 0) {
      EXPECT_GT(s.linear, 0.0);
    }
    if (s.event == NavEvent::STUCK) {
      stuck_at = t;
      EXPECT_EQ(s.linear, 0.0);
      EXPECT_NE(s.reason.find("no progress for 6.1 s at (0.00, 0.00); reversing, then replanning"),
                std::string::npos)
          << s.reason;
    }
    if (s.replanned) break;
  }
  EXPECT_EQ(collapse(events), (std::vector<NavEvent>{NavEvent::FOLLOWING, NavEvent::STUCK,
                                                     NavEvent::BACKING_OFF, NavEvent::FOLLOWING}));
  EXPECT_NEAR(stuck_at, 6.1, 0.05);
  EXPECT_EQ(replans, 1);
}

TEST(NavigationSupervisor, StuckWithoutBackOffOnlyReports) {
  SupervisorParams p = slaveParams();
  p.stuck_backs_off = false;
  NavigationSupervisor sup(p);
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  NavStep s;
  double t = 0.0;
  for (; t < 7.0 && s.event != NavEvent::STUCK; t += kDt) s = sup.step(pose, {}, {}, t);
  ASSERT_EQ(s.event, NavEvent::STUCK);
  EXPECT_EQ(s.reason.find("reversing"), std::string::npos);
  EXPECT_FALSE(sup.backingOff(t));
  EXPECT_EQ(sup.step(pose, {}, {}, t).event, NavEvent::FOLLOWING);
}

TEST(NavigationSupervisor, WaitingForARobotIsNotStuck) {
  SupervisorParams p = slaveParams();
  p.replan_after = 0.0;  // never replan: wait
  NavigationSupervisor sup(p);
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  for (double t = 0.0; t < 20.0; t += kDt)
    ASSERT_EQ(sup.step(pose, {}, {{0.8, 0.0}}, t).event, NavEvent::BLOCKED) << t;
}

TEST(NavigationSupervisor, MarkProgressRestartsTheStuckClock) {
  NavigationSupervisor sup(slaveParams());
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  for (double t = 0.0; t < 5.0; t += kDt) sup.step(pose, {}, {}, t);
  sup.markProgress(5.0);
  EXPECT_EQ(sup.step(pose, {}, {}, 6.5).event, NavEvent::FOLLOWING);  // 1.5 s after the mark
  EXPECT_EQ(sup.step(pose, {}, {}, 11.2).event, NavEvent::STUCK);
}

TEST(NavigationSupervisor, BudgetExceeded) {
  SupervisorParams p = slaveParams();
  p.budget = 5.0;
  p.replan_after = 0.0;
  NavigationSupervisor sup(p);
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  std::vector<NavEvent> events;
  double t = 0.0;
  for (; t < 6.0; t += kDt) {
    const NavStep s = sup.step(pose, {}, {{0.8, 0.0}}, t);
    events.push_back(s.event);
    if (s.event == NavEvent::BUDGET_EXCEEDED) {
      EXPECT_EQ(s.linear, 0.0);
      EXPECT_NE(s.reason.find("budget of 5 s"), std::string::npos) << s.reason;
      break;
    }
  }
  EXPECT_EQ(collapse(events),
            (std::vector<NavEvent>{NavEvent::BLOCKED, NavEvent::BUDGET_EXCEEDED}));
  EXPECT_GT(t, 5.0);
  // shift() moves the budget: time the robot could not act does not count.
  sup.start({{0, 0}, {4, 0}}, pose, 10.0);
  sup.shift(3.0);
  EXPECT_EQ(sup.step(pose, {}, {{0.8, 0.0}}, 17.5).event, NavEvent::BLOCKED);
  EXPECT_EQ(sup.step(pose, {}, {{0.8, 0.0}}, 18.5).event, NavEvent::BUDGET_EXCEEDED);
}

TEST(NavigationSupervisor, BlockedTimeoutCountsAcrossReplans) {
  SupervisorParams p = slaveParams();
  p.blocked_timeout = 8.0;
  NavigationSupervisor sup(p);
  int replans = 0;
  sup.setReplanner([&](const Pose2D&) {
    ++replans;
    return std::optional<std::vector<Point2D>>(std::vector<Point2D>{{0, 0}, {4, 0}});
  });
  const Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {4, 0}}, pose, 0.0);
  NavStep s;
  double t = 0.0;
  for (; t < 10.0 && s.event != NavEvent::BLOCKED_TIMEOUT; t += kDt)
    s = sup.step(pose, {}, {{0.8, 0.0}}, t);
  EXPECT_EQ(s.event, NavEvent::BLOCKED_TIMEOUT);
  EXPECT_EQ(replans, 2);  // at ~3.1 s and ~6.2 s
  EXPECT_NEAR(t, 8.2, 0.15);
}

TEST(NavigationSupervisor, NonFinitePoseStopsAndChangesNothing) {
  NavigationSupervisor sup(slaveParams());
  Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {2, 0}}, pose, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const NavStep bad = sup.step({nan, 0, 0}, {}, {}, 0.0);
  EXPECT_EQ(bad.event, NavEvent::BLOCKED);
  EXPECT_EQ(bad.linear, 0.0);
  EXPECT_FALSE(bad.reason.empty());
  EXPECT_EQ(sup.step(pose, {}, {}, nan).event, NavEvent::BLOCKED);
  // The path is intact: the robot still gets there.
  double t = 0.1;
  NavStep s;
  for (int i = 0; i < 200 && s.event != NavEvent::ARRIVED; ++i, t += kDt) {
    s = sup.step(pose, {}, {}, t);
    integrate(s, &pose);
  }
  EXPECT_EQ(s.event, NavEvent::ARRIVED);
}

namespace {

/// The master's parameter set (MasterExplorationLoop: masterSupervisorParams()).
SupervisorParams masterParams() {
  SupervisorParams p;
  p.stuck_time = 20.0;
  p.progress_distance = 0.3;
  p.progress_turn = 1e9;
  p.stuck_backs_off = false;
  p.replan_after = 0.0;
  p.blocked_timeout = 15.0;
  p.budget = 0.0;
  return p;
}

}  // namespace

TEST(NavigationSupervisor, DrivenTimeCountsForStuckAndBudgetNotTheClock) {
  // A starved driver integrates 0.05 s per 0.1 s of clock: the stuck rule waits for 20 s of
  // driven time (40 s of clock), and the budget given to start() counts driven time too.
  NavigationSupervisor sup(masterParams());
  const Pose2D pose{0, 0, 0};
  navigation::ProgressClock clock{pose, 0.0, true};
  sup.start({{0, 0}, {10, 0}}, pose, 0.0, 100.0, &clock);
  double t = 0.0, stuck_at = -1.0;
  for (int i = 0; i < 600 && stuck_at < 0.0; ++i) {
    t += kDt;
    clock.driven += 0.05;
    const NavStep s = sup.step(pose, {}, {}, t, &clock);  // the robot does not move
    if (s.event == NavEvent::STUCK) {
      stuck_at = t;
      EXPECT_NEAR(s.still, 20.0, 0.1);
      EXPECT_EQ(s.linear, 0.0);
    }
  }
  EXPECT_NEAR(stuck_at, 40.0, 0.2);
  // without the driven time (odometry not heard) the clock counts: stuck after 20 s
  NavigationSupervisor clock_only(masterParams());
  navigation::ProgressClock stale{pose, 0.0, false};
  clock_only.start({{0, 0}, {10, 0}}, pose, 0.0, 100.0, &stale);
  t = 0.0;
  stuck_at = -1.0;
  for (int i = 0; i < 600 && stuck_at < 0.0; ++i) {
    t += kDt;
    stale.driven += 0.05;
    if (clock_only.step(pose, {}, {}, t, &stale).event == NavEvent::STUCK) stuck_at = t;
  }
  EXPECT_NEAR(stuck_at, 20.0, 0.2);
}

TEST(NavigationSupervisor, ProgressIsMeasuredAtTheProgressPose) {
  // The follower's pose is frozen (a starved pose source) while the odometry moves on: no
  // STUCK; with the odometry frozen too, STUCK after stuck_time. Turning is no progress here.
  NavigationSupervisor sup(masterParams());
  const Pose2D frozen{0, 0, 0};
  navigation::ProgressClock clock{frozen, 0.0, true};
  sup.start({{0, 0}, {50, 0}}, frozen, 0.0, 0.0, &clock);
  double t = 0.0;
  for (int i = 0; i < 400; ++i) {
    t += kDt;
    clock.driven += kDt;
    clock.pose.x += 0.02;  // 0.2 m/s on the odometry
    ASSERT_NE(sup.step(frozen, {}, {}, t, &clock).event, NavEvent::STUCK) << t;
  }
  NavEvent last = NavEvent::IDLE;
  for (int i = 0; i < 400 && last != NavEvent::STUCK; ++i) {
    t += kDt;
    clock.driven += kDt;
    clock.pose.theta = exploration::normalizeAngle(clock.pose.theta + 0.05);  // turning only
    last = sup.step(frozen, {}, {}, t, &clock).event;
  }
  EXPECT_EQ(last, NavEvent::STUCK);
}

TEST(NavigationSupervisor, BudgetGivenToStartReplacesTheParameter) {
  SupervisorParams p = slaveParams();
  p.budget = 300.0;
  NavigationSupervisor sup(p);
  Pose2D pose{0, 0, 0};
  sup.start({{0, 0}, {100, 0}}, pose, 0.0, 5.0);
  NavEvent e = NavEvent::IDLE;
  double t = 0.0;
  for (int i = 0; i < 100 && e != NavEvent::BUDGET_EXCEEDED; ++i) {
    t += kDt;
    const NavStep s = sup.step(pose, {}, {}, t);
    e = s.event;
    integrate(s, &pose);
  }
  EXPECT_EQ(e, NavEvent::BUDGET_EXCEEDED);
  EXPECT_NEAR(t, 5.0, 0.15);
  // a NaN driven time is bad input: a stop, nothing changes
  navigation::ProgressClock bad{pose, std::numeric_limits<double>::quiet_NaN(), true};
  sup.start({{0, 0}, {100, 0}}, pose, t, 50.0, &bad);
  const NavStep s = sup.step(pose, {}, {}, t + kDt, &bad);
  EXPECT_EQ(s.event, NavEvent::BLOCKED);
  EXPECT_EQ(s.linear, 0.0);
}

TEST(NavigationSupervisor, HeldTurnOnTheSpotTurnsTheOtherWay) {
  // The goal is behind the robot, a little to its right: the follower turns right on the spot.
  // A wall beside the body holds that turn (the body disc ahead of the wheel axis swings into
  // it; coop_sim on willow: masters held turning for up to 1,300 s); turning left is free.
  // After held_turn_time without a turn the robot turns left the long way round and arrives;
  // with the rule off it never turns and is stuck.
  for (bool rule : {true, false}) {
    SupervisorParams p = slaveParams();
    p.stuck_backs_off = false;
    if (!rule) p.held_turn_time = 0.0;
    NavigationSupervisor sup(p);
    Pose2D pose{0, 0, 0};
    sup.start({{0, 0}, {-3.0, -0.5}}, pose, 0.0);
    std::vector<NavEvent> events;
    int right = 0, left = 0, held_lines = 0;
    for (double t = 0.0; t < 60.0; t += kDt) {
      const NavStep s = sup.step(pose, {}, {}, t);
      events.push_back(s.event);
      if (s.event == NavEvent::ARRIVED || s.event == NavEvent::STUCK) break;
      if (s.reason.find("turn on the spot held for 2.0 s at (0.00, 0.00); turning the other way") !=
          std::string::npos)
        ++held_lines;
      if (s.linear == 0.0 && s.angular < 0.0) ++right;
      if (s.linear == 0.0 && s.angular > 0.0) ++left;
      if (s.angular < 0.0 && s.linear == 0.0) continue;  // held: the turn right does not happen
      integrate(s, &pose);
    }
    if (rule) {
      EXPECT_EQ(events.back(), NavEvent::ARRIVED);
      EXPECT_EQ(held_lines, 1);
      EXPECT_NEAR(right, 21, 1);  // 2 s held, then the other way
      EXPECT_GT(left, 20);
    } else {
      EXPECT_EQ(events.back(), NavEvent::STUCK);
      EXPECT_EQ(left, 0);
    }
  }
}
