// Makespan evaluator and baselines: Hungarian on known matrices, exhaustive optimum on
// instances with a known answer, and optimum <= every strategy on random small instances.
#include <gtest/gtest.h>

#include <random>

#include "allocation_instances.h"
#include "coop_mapping/allocation/baselines.h"

using namespace coop_mapping::allocation;
using coop_mapping::allocation::testing::randomInstance;

TEST(AllocationBaselines, HungarianSolvesKnownMatrices) {
  // [[4,1,3],[2,0,5],[3,2,2]]: optimum 1 + 2 + 2 = 5 with rows -> columns (1, 0, 2).
  const std::vector<std::vector<double>> c{{4, 1, 3}, {2, 0, 5}, {3, 2, 2}};
  EXPECT_EQ(hungarian(c), (std::vector<size_t>{1, 0, 2}));
  // Rectangular 2x4.
  const std::vector<std::vector<double>> r{{9, 9, 1, 9}, {9, 9, 2, 3}};
  EXPECT_EQ(hungarian(r), (std::vector<size_t>{2, 3}));
  EXPECT_TRUE(hungarian({}).empty());
}

TEST(AllocationBaselines, MakespanModelIsTravelAtSpeedPlusScanTime) {
  std::vector<AllocTask> tasks{{1, {3, 4}, 0, 0}, {2, {3, 8}, 0, 0}};
  std::vector<AllocSlave> slaves{{"a", {0, 0}, 0.5}, {"b", {0, 0}, 1.0}};
  Assignment a;
  a.lists = {{1, 2}, {}};
  MakespanParams mp;
  mp.scan_time = 10.0;
  const MakespanResult r = evaluateMakespan(a, tasks, slaves, mp);
  EXPECT_DOUBLE_EQ(r.slave_travel[0], 9.0);             // 5 + 4
  EXPECT_DOUBLE_EQ(r.slave_time[0], 9.0 / 0.5 + 20.0);  // 38 s
  EXPECT_DOUBLE_EQ(r.slave_time[1], 0.0);
  EXPECT_DOUBLE_EQ(r.makespan, 38.0);
}

TEST(AllocationBaselines, OptimumOnAKnownInstance) {
  // Two slaves at the two ends of a line of 4 places: each takes its two nearest.
  std::vector<AllocTask> tasks;
  for (uint32_t k = 0; k < 4; ++k) tasks.push_back({k, {1.0 + k, 0.0}, 0, 0});
  std::vector<AllocSlave> slaves{{"a", {0, 0}, 1.0}, {"b", {5, 0}, 1.0}};
  MakespanParams mp;
  mp.scan_time = 1.0;
  double opt = 0.0;
  const Assignment a = optimalAssignment(tasks, slaves, mp, &opt);
  ASSERT_TRUE(a.ok()) << a.error;
  EXPECT_DOUBLE_EQ(opt, 2.0 + 2.0);  // drive 2 m, scan twice
  EXPECT_EQ(a.lists[0], (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(a.lists[1], (std::vector<uint32_t>{3, 2}));
  EXPECT_DOUBLE_EQ(evaluateMakespan(a, tasks, slaves, mp).makespan, opt);
  // Too large for exhaustive search: rejected with a reason.
  std::vector<AllocTask> big;
  for (uint32_t k = 0; k < 13; ++k) big.push_back({k, {1.0 * k, 0.0}, 0, 0});
  EXPECT_NE(optimalAssignment(big, slaves, mp, &opt).error.find("too large"), std::string::npos);
}

TEST(AllocationBaselines, OptimumBoundsEveryStrategyOnRandomInstances) {
  std::mt19937 rng(5);
  MakespanParams mp;
  mp.scan_time = 20.0;
  for (int rep = 0; rep < 40; ++rep) {
    std::vector<AllocTask> tasks;
    std::vector<AllocSlave> slaves;
    randomInstance(&rng, 4 + rep % 6, 2 + rep % 2, 15.0, 15.0, &tasks, &slaves);
    AllocationParams p;
    p.sensor_range = 2.0;
    p.exploration_start = {0.5, 0.5};
    double opt = 0.0;
    const Assignment o = optimalAssignment(tasks, slaves, mp, &opt);
    ASSERT_TRUE(o.ok());
    EXPECT_NEAR(evaluateMakespan(o, tasks, slaves, mp).makespan, opt, 1e-6);
    // Lower bound: the farthest task must be reached and scanned by someone.
    double lb = 0.0;
    for (const auto& t : tasks) {
      double best = 1e300;
      for (const auto& s : slaves) best = std::min(best, euclidean(s.position, t.place) / s.speed);
      lb = std::max(lb, best + mp.scan_time);
    }
    EXPECT_GE(opt, lb - 1e-9);
    std::vector<Assignment> others{
        allocateCentralized(tasks, slaves, p),   allocateDistributed(tasks, slaves, p),
        allocateCentralizedV1(tasks, slaves, p), allocateDistributedV1(tasks, slaves, p),
        hungarianAssignment(tasks, slaves, p),   greedyAuction(tasks, slaves, mp)};
    for (const auto& a : others) {
      ASSERT_TRUE(a.ok());
      ASSERT_EQ(a.totalTasks(), tasks.size());
      EXPECT_GE(evaluateMakespan(a, tasks, slaves, mp).makespan, opt - 1e-6);
    }
  }
}
