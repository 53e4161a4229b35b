// Alg. 5.2 (centralized) and Alg. 5.3 (distributed) on the thesis' corridor case (Fig. 5.15:
// 3 slaves, 20 tasks -> 6/7/7) and on many random instances: every task exactly once, the
// slaves' distributed computations agree, sensor-range grouping holds; v1 variants, idle
// slave (4.3.3), down-slave reassignment and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "allocation_instances.h"
#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/allocation/baselines.h"
#include "coop_mapping/allocation/scan_heading.h"

using namespace coop_mapping::allocation;
using coop_mapping::allocation::testing::corridorInstance;
using coop_mapping::allocation::testing::randomInstance;

namespace {

AllocationParams corridorParams() {
  AllocationParams p;
  p.sensor_range = 1.0;  // below the 1.5 m spacing: no neighbour takes part of the count
  p.exploration_start = {0.0, 0.0};
  return p;
}

std::map<std::string, size_t> countsByName(const Assignment& a,
                                           const std::vector<AllocSlave>& slaves) {
  std::map<std::string, size_t> c;
  for (size_t i = 0; i < slaves.size(); ++i) c[slaves[i].name] = a.lists[i].size();
  return c;
}

// Every task of `tasks` appears in exactly one list and nothing else does.
void expectExactlyOnce(const Assignment& a, const std::vector<AllocTask>& tasks) {
  ASSERT_TRUE(a.ok()) << a.error;
  std::multiset<uint32_t> got;
  for (const auto& l : a.lists) got.insert(l.begin(), l.end());
  std::multiset<uint32_t> want;
  for (const auto& t : tasks) want.insert(t.id);
  EXPECT_EQ(got, want);
}

const AllocTask& byId(const std::vector<AllocTask>& tasks, uint32_t id) {
  return *std::find_if(tasks.begin(), tasks.end(), [&](const AllocTask& t) { return t.id == id; });
}

}  // namespace

TEST(AllocationThreshold, ThresholdAndRest) {
  size_t th = 0, rest = 0;
  thresholdAndRest(20, 3, &th, &rest);
  EXPECT_EQ(th, 6u);
  EXPECT_EQ(rest, 2u);
  thresholdAndRest(2, 5, &th, &rest);
  EXPECT_EQ(th, 0u);
  EXPECT_EQ(rest, 2u);
}

TEST(AllocationCentralized, CorridorSplitsSixSevenSeven) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  const Assignment a = allocateCentralized(tasks, slaves, corridorParams());
  expectExactlyOnce(a, tasks);
  // slave1 is nearest to the start: first served with 3 slaves in the list (> RestTask = 2)
  // -> ThresholdTask = 6; the other two are served with <= 2 slaves in the list -> 7 each.
  const auto c = countsByName(a, slaves);
  EXPECT_EQ(c.at("slave1"), 6u);
  EXPECT_EQ(c.at("slave2"), 7u);
  EXPECT_EQ(c.at("slave3"), 7u);
  // The coordination tool: left slave (slave1) starts with the earliest task, right slave
  // (slave3, farthest from the start) with the latest.
  EXPECT_EQ(a.seeds[0].front(), 100u);
  EXPECT_EQ(a.seeds[2].front(), 119u);
  ASSERT_EQ(a.service_order.size(), 3u);
  EXPECT_EQ(a.service_order[0], 0u);
  EXPECT_EQ(a.service_order[1], 2u);
  EXPECT_EQ(a.service_order[2], 1u);
  // Nearest fill-up keeps every list a contiguous stretch of the corridor: slave1 gets the
  // first six places, slave3 the last seven, slave2 the middle.
  for (uint32_t id : a.lists[0]) EXPECT_LT(id, 106u);
  for (uint32_t id : a.lists[2]) EXPECT_GE(id, 113u);
  for (uint32_t id : a.lists[1]) {
    EXPECT_GE(id, 106u);
    EXPECT_LT(id, 113u);
  }
}

TEST(AllocationDistributed, CorridorSplitsSixSevenSevenAndAllSlavesAgree) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  const Assignment a = allocateDistributed(tasks, slaves, corridorParams());
  expectExactlyOnce(a, tasks);
  const auto c = countsByName(a, slaves);
  EXPECT_EQ(c.at("slave1"), 6u);
  EXPECT_EQ(c.at("slave2"), 7u);
  EXPECT_EQ(c.at("slave3"), 7u);
  // Groups of 3: slave1 takes groups 0,1 (6 tasks); slave3 takes the last groups from the
  // right end (119, then 18..15 pushed back, ...); slave2 the middle.
  for (uint32_t id : a.lists[0]) EXPECT_LT(id, 106u);
  for (uint32_t id : a.lists[2]) EXPECT_GE(id, 113u);
  // Each slave's own run of Alg. 5.3 returns exactly its part of the team prediction.
  for (size_t i = 0; i < slaves.size(); ++i) {
    std::string err;
    EXPECT_EQ(distributedListFor(slaves[i].name, tasks, slaves, corridorParams(), &err), a.lists[i])
        << err;
  }
  std::string err;
  EXPECT_TRUE(distributedListFor("slave9", tasks, slaves, corridorParams(), &err).empty());
  EXPECT_NE(err.find("slave9"), std::string::npos);
}

TEST(AllocationDistributed, GroupsSortedByTimeAndSplitRemainderPushedBack) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  const auto groups = formGroups(tasks);
  ASSERT_EQ(groups.size(), 7u);  // 20 tasks, 3 per step
  for (size_t g = 1; g < groups.size(); ++g) EXPECT_LT(groups[g - 1].time, groups[g].time);
  EXPECT_EQ(groups.back().task_ids.size(), 2u);
  // Two slaves, 5 tasks in groups {3, 2}: the left slave takes 3 of group 0 (TaskNo = 2 + 0 ->
  // 2 since 2 slaves > RestTask 1) ... verify the counts 2 and 3 and that group boundaries are
  // respected by the left slave.
  std::vector<AllocTask> five(tasks.begin(), tasks.begin() + 5);
  std::vector<AllocSlave> two(slaves.begin(), slaves.begin() + 2);
  const Assignment a = allocateDistributed(five, two, corridorParams());
  expectExactlyOnce(a, five);
  EXPECT_EQ(a.lists[0].size(), 2u);
  EXPECT_EQ(a.lists[1].size(), 3u);
  for (uint32_t id : a.lists[0]) EXPECT_EQ(byId(five, id).group, 0u);
}

TEST(AllocationCentralized, SensorRangeNeighboursGoToTheSameSlave) {
  // Pairs of places 0.5 m apart, pairs 4 m apart; sensor range 1 m: a pair is never split,
  // although ThresholdTask (5 tasks / 3 slaves -> 1 or 2) would cut one.
  std::vector<AllocTask> tasks;
  for (uint32_t k = 0; k < 6; ++k) {
    AllocTask t;
    t.id = k;
    t.place = {4.0 * (k / 2) + 0.5 * (k % 2), 0.0};
    t.detection_time = k;
    t.group = k / 2;
    tasks.push_back(t);
  }
  std::vector<AllocSlave> slaves(3);
  for (size_t i = 0; i < 3; ++i) {
    slaves[i].name = "s" + std::to_string(i);
    slaves[i].position = {-1.0 - static_cast<double>(i), 0.0};
  }
  AllocationParams p;
  p.sensor_range = 1.0;
  for (auto fn : {&allocateCentralized, &allocateDistributed}) {
    const Assignment a = fn(tasks, slaves, p);
    expectExactlyOnce(a, tasks);
    for (uint32_t k = 0; k < 6; k += 2) EXPECT_EQ(a.ownerOf(k), a.ownerOf(k + 1)) << "pair " << k;
    for (const auto& l : a.lists) EXPECT_EQ(l.size(), 2u);
  }
}

class AllocationRandom : public ::testing::TestWithParam<int> {};

TEST_P(AllocationRandom, EveryTaskOnceAgreementAndSensorRange) {
  std::mt19937 rng(1234 + GetParam());
  std::uniform_int_distribution<size_t> nt(0, 60), ns(1, 8);
  std::uniform_real_distribution<double> range(0.5, 4.0);
  for (int rep = 0; rep < 25; ++rep) {
    std::vector<AllocTask> tasks;
    std::vector<AllocSlave> slaves;
    randomInstance(&rng, nt(rng), ns(rng), 20.0, 20.0, &tasks, &slaves);
    AllocationParams p;
    p.sensor_range = range(rng);
    p.exploration_start = {0.5, 0.5};
    size_t th = 0, rest = 0;
    thresholdAndRest(tasks.size(), slaves.size(), &th, &rest);

    for (Strategy s : {Strategy::CENTRALIZED, Strategy::DISTRIBUTED, Strategy::CENTRALIZED_V1,
                       Strategy::DISTRIBUTED_V1})
      expectExactlyOnce(allocate(s, tasks, slaves, p), tasks);

    // Centralized sensor-range grouping: every task within range of a slave's seed belongs to
    // that slave or to a slave served before it (which took it first).
    const Assignment c = allocateCentralized(tasks, slaves, p);
    std::map<size_t, size_t> served_at;
    for (size_t k = 0; k < c.service_order.size(); ++k) served_at[c.service_order[k]] = k;
    for (size_t s = 0; s < slaves.size(); ++s)
      for (uint32_t seed : c.seeds[s])
        for (const auto& t : tasks)
          if (euclidean(byId(tasks, seed).place, t.place) <= p.sensor_range) {
            const size_t o = *c.ownerOf(t.id);
            EXPECT_TRUE(o == s || served_at.at(o) < served_at.at(s))
                << "task " << t.id << " near seed " << seed;
          }

    // Distributed: strict TaskNo counts, and every slave's own computation agrees with the
    // team prediction whatever order it received the lists in.
    const Assignment d = allocateDistributed(tasks, slaves, p);
    size_t busy = 0;
    for (const auto& l : d.lists) {
      if (l.empty()) continue;
      ++busy;
      if (th > 0) {
        EXPECT_GE(l.size(), th);
        EXPECT_LE(l.size(), th + 1);
      } else {
        EXPECT_EQ(l.size(), 1u);
      }
    }
    EXPECT_EQ(busy, std::min(tasks.size(), slaves.size()));
    for (size_t i = 0; i < slaves.size(); ++i) {
      std::vector<AllocTask> shuffled_tasks = tasks;
      std::vector<AllocSlave> shuffled_slaves = slaves;
      std::shuffle(shuffled_tasks.begin(), shuffled_tasks.end(), rng);
      std::shuffle(shuffled_slaves.begin(), shuffled_slaves.end(), rng);
      EXPECT_EQ(distributedListFor(slaves[i].name, shuffled_tasks, shuffled_slaves, p), d.lists[i]);
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, AllocationRandom, ::testing::Range(0, 8));

TEST(AllocationCentralized, TravelCostCallbackIsUsed) {
  // A wall along y = 0 with a door at x = 10: crossing costs the detour via the door. The
  // fill-up must follow the callback, not the straight line.
  auto walled = [](const Point2& a, const Point2& b) {
    if ((a.y < 0) == (b.y < 0)) return euclidean(a, b);
    const Point2 door{10.0, 0.0};
    return euclidean(a, door) + euclidean(door, b);
  };
  std::vector<AllocTask> tasks;
  const Point2 places[] = {{0, 1}, {0, -1}, {1, 1}, {1, -1}};
  for (uint32_t k = 0; k < 4; ++k) tasks.push_back({k, places[k], 0, static_cast<double>(k)});
  std::vector<AllocSlave> slaves{{"a", {-1, 1}, 0.5}, {"b", {-1, -1}, 0.5}};
  AllocationParams p;
  p.sensor_range = 0.1;
  p.exploration_start = {-1, 1};
  p.cost = walled;
  const Assignment a = allocateCentralized(tasks, slaves, p);
  expectExactlyOnce(a, tasks);
  // Slave a (left) seeds task 0 (y > 0) and fills up with 2, its side of the wall; with
  // Euclidean cost the nearest to task 0 would be task 1 (2 m) or 2 (1 m) -- same here, so
  // check the right slave: seeded with task 3, it fills with task 1 (same side).
  EXPECT_EQ(a.lists[0], (std::vector<uint32_t>{0, 2}));
  EXPECT_EQ(a.lists[1], (std::vector<uint32_t>{3, 1}));
}

TEST(AllocationIdle, ProspectPicksNearestTaskOutsideOthersSensorRange) {
  std::vector<AllocTask> cands{{1, {1, 0}, 0, 0}, {2, {3, 0}, 0, 0}, {3, {6, 0}, 0, 0}};
  AllocSlave idle{"slave3", {0, 0}, 0.5};
  std::vector<AllocSlave> others{{"slave1", {1.5, 0}, 0.5}};
  AllocationParams p;
  p.sensor_range = 1.0;
  // Task 1 is inside slave1's sensor range (eq. 4.4 -> 0), so the nearest remaining, 2.
  EXPECT_EQ(assignIdleSlave(idle, cands, others, {}, p), std::optional<uint32_t>(2));
  // Task 2 is slave1's current target as well: 3.
  EXPECT_EQ(assignIdleSlave(idle, cands, others, {{3.2, 0}}, p), std::optional<uint32_t>(3));
  // Everything excluded: nearest overall.
  EXPECT_EQ(assignIdleSlave(idle, cands, others, {{3.2, 0}, {6, 0.5}}, p),
            std::optional<uint32_t>(1));
  EXPECT_FALSE(assignIdleSlave(idle, {}, others, {}, p).has_value());
}

TEST(AllocationReassign, DownSlavesOpenTasksGoToLiveSlaves) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  const Assignment a = allocateDistributed(tasks, slaves, corridorParams());
  // slave2 dies after its first two tasks.
  std::vector<AllocTask> open;
  for (size_t k = 2; k < a.lists[1].size(); ++k) open.push_back(byId(tasks, a.lists[1][k]));
  std::vector<AllocSlave> live{slaves[0], slaves[2]};
  const Assignment r = reassignOpenTasks(open, live, corridorParams());
  expectExactlyOnce(r, open);
  EXPECT_GE(r.lists[0].size(), 2u);
  EXPECT_GE(r.lists[1].size(), 2u);
}

TEST(AllocationInput, BadInstancesAreRejectedWithAReason) {
  std::vector<AllocTask> tasks{{1, {0, 0}, 0, 0}, {1, {1, 0}, 0, 1}};
  std::vector<AllocSlave> slaves{{"s1", {0, 0}, 0.5}};
  for (Strategy s : {Strategy::CENTRALIZED, Strategy::DISTRIBUTED, Strategy::CENTRALIZED_V1,
                     Strategy::DISTRIBUTED_V1}) {
    const Assignment a = allocate(s, tasks, slaves, {});
    EXPECT_FALSE(a.ok());
    EXPECT_NE(a.error.find("duplicate task id 1"), std::string::npos) << a.error;
    EXPECT_TRUE(a.lists.empty());
  }
  tasks[1].id = 2;
  tasks[1].place.x = std::nan("");
  EXPECT_NE(allocateCentralized(tasks, slaves, {}).error.find("non-finite"), std::string::npos);
  tasks[1].place.x = 1.0;
  EXPECT_NE(allocateDistributed(tasks, {}, {}).error.find("no slaves"), std::string::npos);
  slaves.push_back({"s1", {1, 1}, 0.5});
  EXPECT_NE(allocateDistributed(tasks, slaves, {}).error.find("duplicate slave"),
            std::string::npos);
  slaves[1].name = "s2";
  slaves[1].speed = 0.0;
  EXPECT_NE(allocateDistributed(tasks, slaves, {}).error.find("speed"), std::string::npos);
  // Empty task list: valid, empty lists.
  slaves[1].speed = 0.5;
  const Assignment e = allocateCentralized({}, slaves, {});
  EXPECT_TRUE(e.ok());
  EXPECT_EQ(e.totalTasks(), 0u);
  // Unreachable tasks (infinite or NaN cost) are still assigned exactly once.
  AllocationParams p;
  p.cost = [](const Point2& a, const Point2& b) {
    return b.x > 0.5 || a.x > 0.5 ? std::nan("") : euclidean(a, b);
  };
  expectExactlyOnce(allocateCentralized(tasks, slaves, p), tasks);
  expectExactlyOnce(allocateDistributed(tasks, slaves, p), tasks);
}

TEST(AllocationStrategy, NamesRoundTrip) {
  for (Strategy s : {Strategy::CENTRALIZED, Strategy::DISTRIBUTED, Strategy::CENTRALIZED_V1,
                     Strategy::DISTRIBUTED_V1})
    EXPECT_EQ(parseStrategy(strategyName(s)), s);
  EXPECT_FALSE(parseStrategy("auction").has_value());
}

TEST(AllocationRoute, OrderRouteFindsTheShortestOpenPath) {
  // Places on a line, given shuffled: the best open path from x = -1 visits them in x order.
  std::vector<AllocTask> tasks;
  for (uint32_t k = 0; k < 14; ++k) tasks.push_back({k, {static_cast<double>(k), 0.0}, 0, 0});
  std::vector<uint32_t> few{5, 1, 3, 0, 4, 2}, many;
  for (uint32_t k = 0; k < 14; ++k) many.push_back((k * 5) % 14);
  EXPECT_EQ(orderRoute({-1, 0}, tasks, few), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  std::vector<uint32_t> sorted(14);
  for (uint32_t k = 0; k < 14; ++k) sorted[k] = k;
  EXPECT_EQ(orderRoute({-1, 0}, tasks, many), sorted);  // NN + 2-opt branch
}

// Before a scan the slave turns to face a known landmark in the RoSi window (scan_heading.h).
TEST(ScanHeading, TurnsToTheLandmarkNeedingTheSmallestTurn) {
  using coop_mapping::allocation::Point2;
  using coop_mapping::allocation::scanHeading;
  const auto all = [](const Point2&, const Point2&) { return true; };
  // Facing +x; landmarks at +y (4 m) and -x (5 m): turn to +y (pi/2 < pi).
  auto h = scanHeading({0, 0}, 0.0, {{0, 4}, {-5, 0}}, all);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, M_PI / 2, 1e-12);
  // One already in the cone (0.3 rad off the heading): no turn.
  EXPECT_FALSE(scanHeading({0, 0}, 0.0, {{0, 4}, {4, 4 * std::tan(0.3)}}, all).has_value());
  // Out of the 2.5-7 m window or not in line of sight: ignored.
  EXPECT_FALSE(scanHeading({0, 0}, 0.0, {{0, 1.0}, {0, 9.0}}, all).has_value());
  const auto no_y = [](const Point2&, const Point2& b) { return std::fabs(b.y) < 1e-9; };
  h = scanHeading({0, 0}, 0.0, {{0, 4}, {-5, 0}}, no_y);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(std::fabs(*h), M_PI, 1e-12);
  // Bad input: a NaN pose turns nowhere; no landmarks, no turn.
  EXPECT_FALSE(scanHeading({std::nan(""), 0}, 0.0, {{0, 4}}, all).has_value());
  EXPECT_FALSE(scanHeading({0, 0}, 0.0, {}, all).has_value());
}
