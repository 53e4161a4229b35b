// Master strategies (thesis 5.4) and the planner (Fig. 4.6): unit checks of the sub-area
// reservations and the dynamic partition, and ROS-free team runs in a 20 x 20 m lab with a
// ray-cast laser that must explore >= 95 % without two robots holding neighbouring targets.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/exploration/strategy.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::SegmentWorld;
using testing_util::uniformGrid;

namespace {

StrategyInput inputFor(const std::string& self, const Pose2D& pose, const OccupancyGrid& g,
                       const DistanceTransform& dt, const std::vector<FrontierRegion>& regions) {
  StrategyInput in;
  in.self = self;
  in.pose = pose;
  in.grid = &g;
  in.dt = &dt;
  in.regions = &regions;
  return in;
}

FrontierRegion regionAt(const OccupancyGrid& g, Cell c) {
  FrontierRegion r;
  r.cells = {c};
  r.target = c;
  r.target_world = g.cellToWorld(c);
  r.centroid = r.target_world;
  return r;
}

SegmentWorld lab20() {
  SegmentWorld w;
  w.box(0, 0, 20, 20);
  w.min_x = 0;
  w.min_y = 0;
  w.max_x = 20;
  w.max_y = 20;
  w.wall(0, 10, 8, 10);  // horizontal wall with a 3 m door at x 8..11
  w.wall(11, 10, 20, 10);
  w.wall(10, 0, 10, 3);  // lower vertical wall, door y 3..6
  w.wall(10, 6, 10, 10);
  w.wall(10, 10, 10, 14);  // upper vertical wall, door y 14..17
  w.wall(10, 17, 10, 20);
  w.wall(3, 14, 7, 14);  // a cupboard
  return w;
}

struct SimRobot {
  std::string name;
  Pose2D pose;
  double speed = 0.2;
  std::unique_ptr<OccupancyGrid> grid;
  std::unique_ptr<ExplorationPlanner> planner;
  bool has_target = false;
  Point2D target;
  double next_time = 0.0;
  bool done = false;
  bool alive = true;
  double travelled = 0.0;
  int steps = 0;
};

struct RunResult {
  double coverage = 0.0;      // of the union of the robots' knowledge (each robot's own grid)
  double min_coverage = 1.0;  // worst single robot grid (maps are exchanged)
  double min_target_separation = 1e9;
  double time = 0.0;
  std::map<std::string, int> steps;
  bool all_done = false;
};

// Event-driven team run: a robot that reaches its target sweeps (two back-to-back 180 deg LMS200
// scans), shares the sweep as an edge map, plans and "drives" (scans every 0.5 m along the path).
RunResult runTeam(const SegmentWorld& world,
                  const std::vector<std::pair<std::string, Pose2D>>& starts,
                  const std::vector<double>& speeds, const StrategyParams& sp, double sensor_range,
                  double kill_time = -1.0, const std::string& kill = "") {
  std::vector<SimRobot> robots;
  std::vector<TeamMember> team;
  GridParams gp;
  gp.width = 120;
  gp.height = 120;
  gp.resolution = 0.2;
  gp.origin_x = -2;
  gp.origin_y = -2;
  for (size_t i = 0; i < starts.size(); ++i) {
    SimRobot r;
    r.name = starts[i].first;
    r.pose = starts[i].second;
    r.speed = speeds[i];
    r.grid = std::make_unique<OccupancyGrid>(gp);
    std::string err;
    PlannerParams pp;
    pp.traversability.robot_radius = 0.3;
    pp.frontier.robot_width = 0.6;
    r.planner = std::make_unique<ExplorationPlanner>(pp, makeStrategy(sp, &err));
    team.push_back(TeamMember{r.name, r.pose, r.speed, true});
    robots.push_back(std::move(r));
  }
  for (auto& r : robots) r.planner->strategy().reset(team, r.name);
  auto scanAt = [&](SimRobot& r, const Pose2D& p, bool share) {
    EdgeMapData em;
    for (double turn : {0.0, M_PI}) {
      const Pose2D q{p.x, p.y, p.theta + turn};
      const LaserScan2D s = world.scan(q, 181, M_PI, 8.0);
      r.grid->insertScan(q, s);
      appendScanToEdgeMap(q, s, 0.2, &em);
    }
    if (!share) return;
    for (auto& o : robots)
      if (&o != &r && o.alive) o.grid->insertEdgeMap(Point2D{p.x, p.y}, em.obstacles, em.free_ends);
  };
  RunResult out;
  double t = 0.0;
  for (int iter = 0; iter < 2000; ++iter) {
    SimRobot* r = nullptr;
    for (auto& c : robots)
      if (c.alive && !c.done && (!r || c.next_time < r->next_time)) r = &c;
    if (!r) {
      out.all_done = true;
      break;
    }
    t = r->next_time;
    if (kill_time >= 0.0 && t >= kill_time) {
      for (auto& c : robots) {
        if (c.name != kill || !c.alive) continue;
        c.alive = false;
        c.has_target = false;
        for (auto& o : robots)
          if (o.alive) {
            o.planner->strategy().onEvent(
                StrategyEvent{StrategyEventType::ROBOT_DOWN, c.name, {}, -1, t});
            o.planner->strategy().updateMember(TeamMember{c.name, c.pose, c.speed, false});
          }
      }
      if (!r->alive) continue;
    }
    scanAt(*r, r->pose, true);  // 360 deg sweep at the current position
    StrategyInput in;
    in.self = r->name;
    in.time = t;
    in.pose = r->pose;
    for (auto& o : robots) {
      if (&o == r || !o.alive) continue;
      if (o.has_target) in.reservations.push_back(Reservation{o.name, o.target, sensor_range});
      r->planner->strategy().updateMember(TeamMember{o.name, o.pose, o.speed, true});
    }
    PlanResult res = r->planner->plan(*r->grid, in);
    for (const auto& e : res.decision.events)
      for (auto& o : robots)
        if (&o != r && o.alive) o.planner->strategy().onEvent(e);
    if (res.region < 0) {
      r->has_target = false;
      if (res.done) r->done = true;  // nothing reachable left for this robot
      r->next_time = t + 10.0;       // else excluded for now: wait and look again
      continue;
    }
    for (auto& o : robots)
      if (&o != r && o.alive && o.has_target)
        out.min_target_separation =
            std::min(out.min_target_separation, distance(o.target, res.target));
    r->has_target = true;
    r->target = res.target;
    ++r->steps;
    // drive: scans every 0.5 m along the path (shared as the node shares them)
    double len = 0.0, since = 0.0;
    Pose2D p = r->pose;
    for (size_t i = 1; i < res.path.size(); ++i) {
      const double d = distance(res.path[i - 1], res.path[i]);
      p = Pose2D{res.path[i].x, res.path[i].y,
                 std::atan2(res.path[i].y - res.path[i - 1].y, res.path[i].x - res.path[i - 1].x)};
      len += d;
      since += d;
      if (since >= 0.5) {
        since = 0.0;
        scanAt(*r, p, true);
      }
    }
    r->pose = p;
    r->travelled += len;
    r->next_time = t + len / r->speed + 5.0;  // + sweep time
  }
  out.time = t;
  GridParams gp2 = gp;
  OccupancyGrid any(gp2);
  const auto free = world.freeMask(any,
                                   starts.front().second.x < 1e9
                                       ? Point2D{starts.front().second.x, starts.front().second.y}
                                       : Point2D{},
                                   0.3);
  size_t total = 0, seen = 0;
  for (size_t i = 0; i < free.size(); ++i) {
    if (!free[i]) continue;
    ++total;
    bool s = false;
    for (auto& r : robots) s = s || r.grid->logOdds()[i] < 0.0f;
    seen += s;
  }
  out.coverage = static_cast<double>(seen) / total;
  for (auto& r : robots) {
    if (r.alive) out.min_coverage = std::min(out.min_coverage, r.grid->exploredFraction(free));
    out.steps[r.name] = r.steps;
  }
  return out;
}

}  // namespace

TEST(ExplorationStrategy, FactoryKnowsTheThreeStrategies) {
  std::string err;
  for (const char* n : {"frontier", "subareas", "dynamic"}) {
    StrategyParams p;
    p.name = n;
    auto s = makeStrategy(p, &err);
    ASSERT_TRUE(s) << n;
    EXPECT_STREQ(s->name(), n);
  }
  StrategyParams bad;
  bad.name = "greedy";
  EXPECT_FALSE(makeStrategy(bad, &err));
  EXPECT_NE(err.find("greedy"), std::string::npos);
}

TEST(ExplorationStrategy, SubareasAreReservedOnceAndRacesResolveByName) {
  const auto g = uniformGrid(100, 50, 0.2, -1.0f);  // 20 x 10 m, all open (strips "touched")
  StrategyParams sp;
  sp.name = "subareas";
  sp.area = Area{0, 0, 20, 10};
  sp.subareas = 4;
  SubareasStrategy s1(sp), s2(sp);
  const std::vector<TeamMember> team{{"master1", {1, 5, 0}, 0.2, true},
                                     {"master2", {19, 5, 0}, 0.2, true}};
  s1.reset(team, "master1");
  s2.reset(team, "master2");
  // frontier regions in strips 0 and 3 only
  std::vector<FrontierRegion> regions{regionAt(g, Cell{10, 25}), regionAt(g, Cell{90, 25})};
  DistanceTransform dt1, dt2;
  TraversabilityParams tp;
  tp.robot_radius = 0;
  dt1.compute(g, tp, {Cell{5, 25}});
  dt2.compute(g, tp, {Cell{95, 25}});
  auto d1 = s1.decide(inputFor("master1", {1, 5, 0}, g, dt1, regions));
  ASSERT_FALSE(d1.events.empty());
  // strips 1 and 2 are open and frontier-free: finished on sight; master1 reserves strip 0
  EXPECT_EQ(d1.events.back().type, StrategyEventType::SUBAREA_RESERVED);
  EXPECT_EQ(d1.events.back().subarea, 0);
  EXPECT_EQ(d1.selection.index, 0);
  for (const auto& e : d1.events) s2.onEvent(e);
  auto d2 = s2.decide(inputFor("master2", {19, 5, 0}, g, dt2, regions));
  EXPECT_EQ(s2.current(), 3);
  EXPECT_EQ(d2.selection.index, 1);
  EXPECT_EQ(s2.reservedBy(0), "master1");
  // Race: both claim strip 3 -> master1 (smaller name) keeps it, master2 lets go.
  s2.onEvent(StrategyEvent{StrategyEventType::SUBAREA_RESERVED, "master1", {}, 3, 0.0});
  EXPECT_EQ(s2.reservedBy(3), "master1");
  s1.onEvent(StrategyEvent{StrategyEventType::SUBAREA_RESERVED, "master2", {}, 0, 0.0});
  EXPECT_EQ(s1.reservedBy(0), "master1");
  // Robot down: its strips are free again.
  s1.onEvent(StrategyEvent{StrategyEventType::ROBOT_DOWN, "master2", {}, -1, 0.0});
  for (int i = 0; i < s1.subareaCount(); ++i) EXPECT_NE(s1.reservedBy(i), "master2");
}

TEST(ExplorationStrategy, DynamicSplitBalancesRemainingTimes) {
  const auto g = uniformGrid(100, 50, 0.2, -1.0f);
  StrategyParams sp;
  sp.name = "dynamic";
  sp.area = Area{0, 0, 20, 10};
  sp.t_task = 10.0;
  DynamicStrategy s(sp);
  s.reset({{"master1", {0, 5, 0}, 0.4, true}, {"master2", {20, 5, 0}, 0.2, true}}, "master1");
  std::vector<FrontierRegion> none;
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0;
  dt.compute(g, tp, {Cell{0, 25}});
  s.decide(inputFor("master1", {0, 5, 0}, g, dt, none));
  EXPECT_EQ(s.lowRobot(), "master1");
  EXPECT_EQ(s.highRobot(), "master2");
  // tpm 2.5 vs 5 s/m: the faster robot gets 2/3 of the corridor
  EXPECT_NEAR(s.split(), 20.0 * 5.0 / 7.5, 1e-9);
  // master1 got to x = 5 and extracted 3 features: tpm = 2.5 + 10 * 3 / 5 = 8.5
  for (int i = 0; i < 3; ++i)
    s.onEvent(StrategyEvent{StrategyEventType::FEATURE_EXTRACTED, "master1", {5, 5}, -1, 0.0});
  EXPECT_NEAR(s.split(), 5.0 + 15.0 * 5.0 / (8.5 + 5.0), 1e-9);
  // master2 finished at x = 12: the rest between 5 and 12 is shared again
  s.onEvent(StrategyEvent{StrategyEventType::SUBAREA_FINISHED, "master2", {12, 5}, -1, 0.0});
  const double tpm2 = 5.0;  // no features
  EXPECT_NEAR(s.split(), 5.0 + 7.0 * tpm2 / (8.5 + tpm2), 1e-9);
  const auto own = s.ownedAreas("master1");
  ASSERT_EQ(own.size(), 1u);
  EXPECT_NEAR(own[0].max_x, s.split(), 1e-9);
  // the other robot down: master1 owns everything
  s.onEvent(StrategyEvent{StrategyEventType::ROBOT_DOWN, "master2", {}, -1, 0.0});
  EXPECT_TRUE(std::isinf(s.split()));
}

TEST(ExplorationStrategy, PlannerBlacklistsATargetAfterTwoFailures) {
  PlannerParams pp;
  ExplorationPlanner planner(pp, nullptr);
  const Point2D t{3.0, 4.0};
  planner.reportFailure(t);
  EXPECT_FALSE(planner.isBlacklisted(t));
  planner.reportFailure(Point2D{3.1, 4.0});
  EXPECT_TRUE(planner.isBlacklisted(t));
  EXPECT_FALSE(planner.isBlacklisted(Point2D{5.0, 4.0}));
}

TEST(ExplorationStrategy, PlannerFindsFrontiersAndPlansAPath) {
  // open 6 x 4 m known block inside unknown space, walls left/bottom
  auto g = uniformGrid(60, 40, 0.1, 0.0f);
  for (int y = 5; y < 35; ++y)
    for (int x = 5; x < 30; ++x) g.setLogOdds(x, y, -1.0f);
  for (int x = 4; x < 31; ++x) g.setLogOdds(x, 4, 1.0f);
  for (int y = 4; y < 36; ++y) g.setLogOdds(4, y, 1.0f);
  for (int x = 21; x < 30; ++x) g.setLogOdds(x, 35, 1.0f);  // splits top and right frontier
  PlannerParams pp;
  pp.traversability.robot_radius = 0.2;
  ExplorationPlanner planner(pp, nullptr);
  StrategyInput in;
  in.self = "master1";
  in.pose = Pose2D{1.0, 1.0, 0.0};
  auto res = planner.plan(g, in);
  ASSERT_GE(res.region, 0);
  EXPECT_FALSE(res.done);
  EXPECT_GE(res.regions.size(), 2u);  // right edge and top edge
  ASSERT_FALSE(res.path.empty());
  EXPECT_NEAR(res.path.back().x, res.target.x, 1e-9);
  EXPECT_NEAR(res.path_length_m, res.decision.evaluations[res.region].distance_m, 1e-4);
  // next best after a failure is a different region
  const int first = res.region;
  ASSERT_TRUE(planner.nextBest(&res));
  EXPECT_NE(res.region, first);
  // nothing unknown left -> done
  auto closed = uniformGrid(20, 20, 0.1, -1.0f);
  in.pose = Pose2D{1.0, 1.0, 0.0};
  const auto r2 = planner.plan(closed, in);
  EXPECT_TRUE(r2.done);
  EXPECT_EQ(r2.region, -1);
}

class TeamRun : public ::testing::TestWithParam<const char*> {};

TEST_P(TeamRun, TwoMastersExploreTheLabWithoutNeighbouringTargets) {
  StrategyParams sp;
  sp.name = GetParam();
  sp.area = Area{0, 0, 20, 20};
  sp.subareas = 4;
  const bool dynamic = sp.name == "dynamic";
  const std::vector<std::pair<std::string, Pose2D>> starts{
      {"master1", {1.5, 1.5, 0.0}},
      {"master2", dynamic ? Pose2D{18.5, 18.5, M_PI} : Pose2D{2.5, 1.5, 0.0}}};
  const auto r = runTeam(lab20(), starts, {0.2, 0.2}, sp, 3.0);
  EXPECT_TRUE(r.all_done);
  EXPECT_GE(r.coverage, 0.95) << sp.name;
  EXPECT_GE(r.min_coverage, 0.90) << sp.name;  // edge maps bring each robot most of the other's map
  EXPECT_GT(r.min_target_separation, 3.0) << sp.name;
  EXPECT_GT(r.steps.at("master1"), 1);
  EXPECT_GT(r.steps.at("master2"), 1);
}

INSTANTIATE_TEST_SUITE_P(Strategies, TeamRun, ::testing::Values("frontier", "subareas", "dynamic"));

TEST(ExplorationStrategy, SurvivorFinishesWhenTheOtherMasterDies) {
  for (const char* name : {"frontier", "subareas"}) {
    StrategyParams sp;
    sp.name = name;
    sp.area = Area{0, 0, 20, 20};
    const auto r = runTeam(lab20(), {{"master1", {1.5, 1.5, 0.0}}, {"master2", {2.5, 1.5, 0.0}}},
                           {0.2, 0.2}, sp, 3.0, /*kill_time=*/120.0, "master2");
    EXPECT_TRUE(r.all_done) << name;
    EXPECT_GE(r.min_coverage, 0.95) << name;  // the survivor's own grid
  }
}

TEST(ExplorationStrategy, SingleRobotAndBaselinesCoverTheLab) {
  for (auto method :
       {SelectionMethod::PROSPECT, SelectionMethod::NEAREST_FRONTIER, SelectionMethod::BURGARD}) {
    StrategyParams sp;
    sp.prospect.method = method;
    const auto r = runTeam(lab20(), {{"master1", {1.5, 1.5, 0.0}}}, {0.2}, sp, 3.0);
    EXPECT_TRUE(r.all_done) << selectionMethodName(method);
    EXPECT_GE(r.coverage, 0.95) << selectionMethodName(method);
  }
}
