// Distributed strategy message layer (Alg. 5.3, 5.5.2 step 4): reservations acknowledged to
// every peer; with lost messages / lost acks and inconsistent views the team still ends with
// a full, conflict-free assignment that every slave agrees on; a down slave's open tasks are
// taken over.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <random>

#include "allocation_instances.h"
#include "coop_mapping/allocation/negotiation.h"

using namespace coop_mapping::allocation;
using coop_mapping::allocation::testing::corridorInstance;
using coop_mapping::allocation::testing::randomInstance;

namespace {

/// A lossy broadcast medium between negotiators (drops each message with probability loss).
struct Network {
  std::map<std::string, Negotiator*> nodes;
  double loss = 0.0;
  std::mt19937 rng{7};
  size_t sent = 0, dropped = 0;
  std::set<std::string> down;

  void step(double now) {
    std::vector<AllocationMessage> all;
    for (auto& kv : nodes) {
      if (down.count(kv.first)) continue;
      for (auto& m : kv.second->poll(now)) all.push_back(m);
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const auto& m : all) {
      ++sent;
      if (u(rng) < loss) {
        ++dropped;
        continue;
      }
      auto it = nodes.find(m.to);
      if (it != nodes.end() && !down.count(m.to)) it->second->receive(m, now);
    }
  }
  /// 5 s of messages in 0.1 s steps after `now`; returns the time then.
  double settle(double now) {
    for (int k = 0; k < 50; ++k) step(now += 0.1);
    return now;
  }
};

/// The slaves' negotiators joined by one lossy Network (not copyable: the network points at
/// the negotiators).
struct Team {
  std::vector<Negotiator> negs;
  Network net;
  Team(const std::vector<AllocSlave>& slaves, const NegotiationParams& p, double loss = 0.0,
       unsigned seed = 7) {
    negs.reserve(slaves.size());
    for (const auto& s : slaves) negs.emplace_back(s.name, p);
    for (size_t i = 0; i < negs.size(); ++i) net.nodes[slaves[i].name] = &negs[i];
    net.loss = loss;
    net.rng.seed(seed);
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  /// Every slave runs Alg. 5.3 with the same view; false when one refuses.
  bool start(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& slaves,
             double now = 0.0) {
    for (auto& n : negs)
      if (!n.start(tasks, slaves, now)) return false;
    return true;
  }
  /// Every slave takes its list of the master's Alg. 5.2 assignment.
  bool startWithLists(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& slaves,
                      const Assignment& a, double now = 0.0) {
    for (size_t i = 0; i < negs.size(); ++i)
      if (!negs[i].startWithList(tasks, slaves, a.lists[i], now)) return false;
    return true;
  }
};

NegotiationParams params() {
  NegotiationParams p;
  p.alloc.sensor_range = 1.0;
  p.resend_interval = 0.5;
  p.quiet_time = 2.0;
  return p;
}

// All live negotiators agree on every task's owner, every owner is live, nobody owns nothing.
void expectFullAndAgreed(const Network& net, const std::vector<AllocTask>& tasks) {
  std::map<uint32_t, std::string> ref;
  bool first = true;
  for (const auto& kv : net.nodes) {
    if (net.down.count(kv.first)) continue;
    const auto own = kv.second->ownership();
    for (const auto& t : tasks) {
      ASSERT_TRUE(own.count(t.id));
      EXPECT_FALSE(own.at(t.id).empty()) << kv.first << " sees task " << t.id << " unowned";
    }
    if (first) {
      ref = own;
      first = false;
    } else {
      EXPECT_EQ(own, ref) << kv.first << " disagrees";
    }
  }
  // Conflict-free: the open lists of the live slaves are disjoint and cover the open tasks.
  std::map<uint32_t, int> count;
  for (const auto& kv : net.nodes) {
    if (net.down.count(kv.first)) continue;
    for (uint32_t id : kv.second->openTasks()) ++count[id];
  }
  for (const auto& t : tasks) {
    const bool done = net.nodes.begin()->second->isDone(t.id);
    if (!done) {
      EXPECT_EQ(count[t.id], 1) << "task " << t.id;
    }
  }
}

}  // namespace

TEST(Negotiation, ConsistentViewsNoLossReproduceAlg53) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  NegotiationParams p = params();
  p.rebalance_at_start = false;  // the Alg. 5.3 prediction alone (rebalancing: tests below)
  Team team(slaves, p);
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.start(tasks, slaves));
  double now = 0.0;
  for (int k = 0; k < 4; ++k) net.step(now += 0.1);
  const Assignment a = allocateDistributed(tasks, slaves, p.alloc);
  for (size_t i = 0; i < negs.size(); ++i) {
    EXPECT_TRUE(negs[i].settled());
    EXPECT_EQ(negs[i].openTasks(), a.lists[i]);
  }
  expectFullAndAgreed(net, tasks);
  // One RESERVE per peer per slave (3 x 2) and one ACK each: 12 messages, nothing re-sent.
  EXPECT_EQ(net.sent, 12u);
}

TEST(Negotiation, LostAcksAndInconsistentViewsStillEndFullAndConflictFree) {
  std::mt19937 rng(99);
  std::normal_distribution<double> jitter(0.0, 3.0);
  int racy = 0;  // instances whose epoch-0 claims overlap or leave tasks unclaimed
  for (int rep = 0; rep < 30; ++rep) {
    std::vector<AllocTask> tasks;
    std::vector<AllocSlave> slaves;
    randomInstance(&rng, 10 + rep, 2 + rep % 5, 20.0, 20.0, &tasks, &slaves);
    Team team(slaves, params(), 0.3, static_cast<unsigned>(rep));
    auto& negs = team.negs;
    auto& net = team.net;
    for (size_t i = 0; i < negs.size(); ++i) {
      // Each slave sees the others' positions with a few metres of error: the predictions
      // differ, so some tasks are claimed twice and some by nobody.
      std::vector<AllocSlave> view = slaves;
      for (size_t j = 0; j < view.size(); ++j)
        if (j != i)
          view[j].position = {view[j].position.x + jitter(rng), view[j].position.y + jitter(rng)};
      ASSERT_TRUE(negs[i].start(tasks, view, 0.0));
    }
    std::map<uint32_t, int> claimed;
    for (auto& n : negs)
      for (uint32_t id : n.openTasks()) ++claimed[id];
    bool race = claimed.size() != tasks.size();
    for (const auto& kv : claimed) race = race || kv.second != 1;
    racy += race ? 1 : 0;
    double now = 0.0;
    for (int k = 0; k < 400; ++k) net.step(now += 0.1);
    EXPECT_GT(net.dropped, 0u);
    for (auto& n : negs) EXPECT_TRUE(n.settled()) << n.self();
    expectFullAndAgreed(net, tasks);
  }
  EXPECT_GE(racy, 10) << "the views should disagree often enough to exercise the races";
}

TEST(Negotiation, DownSlaveOpenTasksAreTakenOver) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  Team team(slaves, params(), 0.2);
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.start(tasks, slaves));
  double now = 0.0;
  now = net.settle(now);
  // Every slave scans two of its tasks, then slave2 dies.
  for (auto& n : negs) {
    const auto open = n.openTasks();
    ASSERT_GE(open.size(), 2u);
    n.markDone(open[0], now);
    n.markDone(open[1], now);
  }
  now = net.settle(now);
  const std::vector<uint32_t> orphaned = negs[1].openTasks();
  ASSERT_EQ(orphaned.size(), 5u);  // 7 - 2
  net.down.insert("slave2");
  negs[0].peerDown("slave2", now);
  negs[2].peerDown("slave2", now);
  for (int k = 0; k < 100; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  size_t taken = 0;
  for (uint32_t id : orphaned) {
    const auto o = negs[0].owner(id);
    ASSERT_TRUE(o.has_value());
    EXPECT_NE(*o, "slave2");
    ++taken;
  }
  EXPECT_EQ(taken, 5u);
  EXPECT_EQ(negs[0].openTasks().size() + negs[2].openTasks().size(), 20u - 6u);
  // Tasks slave2 had finished stay done by slave2.
  size_t done_by_2 = 0;
  for (const auto& kv : negs[0].ownership())
    if (kv.second == "slave2") ++done_by_2;
  EXPECT_EQ(done_by_2, 2u);
}

TEST(Negotiation, BadStartIsRejected) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  Negotiator n("slave7", params());
  std::string err;
  EXPECT_FALSE(n.start(tasks, slaves, 0.0, &err));
  EXPECT_NE(err.find("slave7"), std::string::npos);
  tasks.push_back(tasks.front());
  Negotiator m("slave1", params());
  EXPECT_FALSE(m.start(tasks, slaves, 0.0, &err));
  EXPECT_NE(err.find("duplicate"), std::string::npos);
  EXPECT_TRUE(m.openTasks().empty());
  EXPECT_TRUE(m.poll(1.0).empty());
}

TEST(Negotiation, CentralizedListsAreAnnouncedAndADownSlavesTasksTakenOver) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  NegotiationParams p = params();
  p.alloc.exploration_start = {0.0, 0.0};
  const Assignment c = allocateCentralized(tasks, slaves, p.alloc);  // the master's Alg. 5.2
  Team team(slaves, p, 0.25);
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.startWithLists(tasks, slaves, c));
  double now = 0.0;
  for (int k = 0; k < 60; ++k) net.step(now += 0.1);
  for (size_t i = 0; i < negs.size(); ++i) EXPECT_EQ(negs[i].openTasks(), c.lists[i]);
  expectFullAndAgreed(net, tasks);
  net.down.insert("slave3");
  negs[0].peerDown("slave3", now);
  negs[1].peerDown("slave3", now);
  for (int k = 0; k < 100; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  EXPECT_EQ(negs[0].openTasks().size() + negs[1].openTasks().size(), tasks.size());
  for (uint32_t id : c.lists[2]) EXPECT_NE(*negs[0].owner(id), "slave3");
}

TEST(Negotiation, AnUpdatedListFromTheMasterIsSharedAgainWithoutTheDoneTasks) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  std::vector<AllocTask> first(tasks.begin(), tasks.begin() + 9);
  Team team(slaves, params());
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.start(first, slaves));
  double now = 0.0;
  for (int k = 0; k < 20; ++k) net.step(now += 0.1);
  for (auto& n : negs) n.markDone(n.openTasks().front(), now);  // 3 of 9 done
  for (int k = 0; k < 20; ++k) net.step(now += 0.1);
  // The master found 11 more places: the whole list again.
  ASSERT_TRUE(team.start(tasks, slaves, now));
  for (int k = 0; k < 60; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  size_t open = 0;
  for (auto& n : negs) {
    open += n.openTasks().size();
    // 17 open tasks over 3 slaves: 5 or 6 each (Alg. 5.3 over the open tasks only).
    EXPECT_GE(n.openTasks().size(), 5u);
    EXPECT_LE(n.openTasks().size(), 6u);
  }
  EXPECT_EQ(open, 17u);
}

// 4.3.3: a slave with nothing left gets a task from the busiest slave, chosen by
// assignIdleSlave; the task it is driving to stays with it; a far idle slave gets nothing.
TEST(Negotiation, IdleSlaveGetsATaskHandedOver) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  tasks.resize(9);  // 3 each
  NegotiationParams p = params();
  p.handover_rule = HandoverRule::PROSPECT;  // the thesis' rule (BALANCED: tests below)
  Team team(slaves, p, 0.2);
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.start(tasks, slaves));
  // Before the peers' reservations arrive nobody looks idle (their predicted tasks are unowned).
  EXPECT_FALSE(negs[0].handOverToIdle(std::nullopt, 0.0).has_value());
  double now = 0.0;
  for (int k = 0; k < 40; ++k) net.step(now += 0.1);
  for (auto& n : negs) {
    ASSERT_EQ(n.openTasks().size(), 3u) << n.self();
    EXPECT_FALSE(n.handOverToIdle(n.openTasks().front(), now).has_value()) << "nobody is idle";
  }
  // slave3 finishes its three tasks; slave1 has done one and drives to its second.
  const auto three = negs[2].openTasks();
  negs[2].setPosition(tasks[0].place);
  for (uint32_t id : three) negs[2].markDone(id, now);
  negs[0].markDone(negs[0].openTasks()[0], now);
  for (int k = 0; k < 40; ++k) net.step(now += 0.1);
  const uint32_t busy = negs[0].openTasks()[0];
  const uint32_t spare = negs[0].openTasks()[1];
  // slave2 (3 open) is the busiest, so slave1 (2 open) does not hand over; slave2 does.
  EXPECT_FALSE(negs[0].handOverToIdle(busy, now).has_value());
  const auto h2 = negs[1].handOverToIdle(negs[1].openTasks().front(), now);
  ASSERT_TRUE(h2.has_value());
  EXPECT_EQ(h2->to, "slave3");
  EXPECT_NE(h2->task, negs[1].openTasks().front());
  for (int k = 0; k < 40; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  EXPECT_EQ(negs[2].openTasks(), std::vector<uint32_t>{h2->task});
  EXPECT_EQ(negs[1].openTasks().size(), 2u);
  // slave3 does it; now slave1 and slave2 have 2 each: slave1 (smaller name) hands over its
  // spare task, never the one it drives to.
  negs[2].markDone(h2->task, now);
  for (int k = 0; k < 40; ++k) net.step(now += 0.1);
  EXPECT_FALSE(negs[1].handOverToIdle(std::nullopt, now).has_value());
  const auto h1 = negs[0].handOverToIdle(busy, now);
  ASSERT_TRUE(h1.has_value());
  EXPECT_EQ(h1->task, spare);
  EXPECT_EQ(h1->to, "slave3");
  for (int k = 0; k < 40; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  EXPECT_EQ(negs[0].openTasks(), std::vector<uint32_t>{busy});
  EXPECT_EQ(*negs[1].owner(spare), "slave3");
  EXPECT_FALSE(negs[0].handOverToIdle(busy, now).has_value()) << "nothing spare left";

  // A handover is only worth it when the idle slave is not much further away.
  Team far_team(slaves, p);
  auto& far = far_team.negs;
  auto& net2 = far_team.net;
  ASSERT_TRUE(far_team.start(tasks, slaves));
  now = 0.0;
  for (int k = 0; k < 20; ++k) net2.step(now += 0.1);
  far[2].setPosition({200.0, 0.0});
  for (uint32_t id : far[2].openTasks()) far[2].markDone(id, now);
  for (int k = 0; k < 20; ++k) net2.step(now += 0.1);
  EXPECT_FALSE(far[0].handOverToIdle(far[0].openTasks().front(), now).has_value());
  EXPECT_FALSE(far[1].handOverToIdle(far[1].openTasks().front(), now).has_value());
  // No handovers in the centralized strategy: the master's lists stand.
  Team cen_team(slaves, p);
  auto& cen = cen_team.negs;
  auto& net3 = cen_team.net;
  const Assignment c = allocateCentralized(tasks, slaves, p.alloc);
  ASSERT_TRUE(cen_team.startWithLists(tasks, slaves, c));
  for (int k = 0; k < 20; ++k) net3.step(now += 0.1);
  for (uint32_t id : cen[2].openTasks()) cen[2].markDone(id, now);
  for (int k = 0; k < 20; ++k) net3.step(now += 0.1);
  for (auto& n : cen) EXPECT_FALSE(n.handOverToIdle(std::nullopt, now).has_value());
}

// Execution with handovers on random instances and 20 % message loss: each slave drives to
// its tasks (1 m/s) and scans (5 s), giving work to idle peers on the way. Every task is
// scanned exactly once, all agree, idle slaves got work, and the makespan is not worse than
// without handovers on average.
TEST(Negotiation, HandoversKeepEveryTaskScannedOnceAndShortenTheMakespan) {
  std::mt19937 rng(5);
  int handovers_total = 0, balanced_total = 0;
  double makespan_with = 0.0, makespan_without = 0.0, makespan_balanced = 0.0;
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<AllocTask> tasks;
    std::vector<AllocSlave> slaves;
    randomInstance(&rng, 6 + rep % 9, 2 + rep % 3, 20.0, 20.0, &tasks, &slaves);
    for (auto& s : slaves) s.speed = 1.0;  // as executed below
    for (int mode : {0, 1, 2}) {           // 0: PROSPECT (4.3.3), 1: none, 2: BALANCED (ours)
      const bool handover = mode != 1;
      NegotiationParams p = params();
      p.idle_handover = handover;
      p.handover_rule = mode == 2 ? HandoverRule::BALANCED : HandoverRule::PROSPECT;
      p.scan_time = 5.0;
      Team team(slaves, p, 0.2, static_cast<unsigned>(100 + rep));
      auto& negs = team.negs;
      auto& net = team.net;
      struct Work {
        std::optional<uint32_t> busy;
        double arrive = 0.0, finish = 0.0;
        Point2 pos;
      };
      std::vector<Work> work(slaves.size());
      for (size_t i = 0; i < negs.size(); ++i) work[i].pos = slaves[i].position;
      ASSERT_TRUE(team.start(tasks, slaves));
      std::map<uint32_t, int> scanned;
      double now = 0.0, makespan = 0.0;
      for (int k = 0; k < 6000 && scanned.size() < tasks.size(); ++k) {
        now += 0.1;
        net.step(now);
        for (size_t i = 0; i < negs.size(); ++i) {
          Work& w = work[i];
          Negotiator& n = negs[i];
          if (w.busy) {
            const auto o = n.owner(*w.busy);
            if (now < w.arrive && (!o || *o != n.self())) {
              w.busy.reset();  // handed away or taken while driving: turn to the next one
            } else if (now >= w.finish) {
              ++scanned[*w.busy];
              n.markDone(*w.busy, now);
              w.busy.reset();
              makespan = now;
            }
          }
          if (!w.busy) {
            const auto open = n.openTasks();
            if (!open.empty()) {
              const auto route = orderRoute(w.pos, tasks, open);
              const auto t = std::find_if(tasks.begin(), tasks.end(), [&](const AllocTask& x) {
                return x.id == route.front();
              });
              w.busy = t->id;
              w.arrive = now + euclidean(w.pos, t->place);
              w.finish = w.arrive + 5.0;
              w.pos = t->place;  // (teleports; only the times matter here)
            }
          }
          n.setPosition(w.pos);
          if (n.handOverToIdle(w.busy, now)) ++(mode == 2 ? balanced_total : handovers_total);
        }
      }
      ASSERT_EQ(scanned.size(), tasks.size()) << "rep " << rep;
      for (const auto& kv : scanned) EXPECT_EQ(kv.second, 1) << "task " << kv.first;
      now = net.settle(now);
      expectFullAndAgreed(net, tasks);
      (mode == 0   ? makespan_with
       : mode == 1 ? makespan_without
                   : makespan_balanced) += makespan / 20.0;
    }
  }
  EXPECT_GT(handovers_total, 10);
  EXPECT_GT(balanced_total, 10);
  EXPECT_LE(makespan_with, makespan_without);
  EXPECT_LE(makespan_balanced, makespan_with);
  std::printf(
      "mean makespan with 4.3.3 handovers %.1f s (%d), balanced %.1f s (%d), without "
      "%.1f s\n",
      makespan_with, handovers_total, makespan_balanced, balanced_total, makespan_without);
}

// BALANCED rule (ours), early rebalancing: on a corridor, Alg. 5.3 splits by count and sends
// one slave past the other's tasks to the far end. The rebalanced lists (moved by HANDOVER
// epoch 1, also with lost messages) lower the estimated makespan; every slave's claims agree,
// each handover is reported once by handOverToIdle. With an even layout nothing moves.
TEST(Negotiation, BalancedRebalancingAtStartMovesTasksOnlyWhenItLowersTheMakespan) {
  // Two slaves at x = 0; tasks 1..4 at x = 1..4 (near), 5..6 at x = 40, 41 (far).
  std::vector<AllocTask> tasks;
  for (uint32_t i = 1; i <= 4; ++i) tasks.push_back(AllocTask{i, {double(i), 0.0}, 0, double(i)});
  tasks.push_back(AllocTask{5, {40.0, 0.0}, 1, 5.0});
  tasks.push_back(AllocTask{6, {41.0, 0.0}, 1, 6.0});
  std::vector<AllocSlave> slaves{{"slave1", {0.0, 0.0}, 1.0}, {"slave2", {0.0, 1.0}, 1.0}};
  NegotiationParams p = params();
  p.scan_time = 10.0;
  // The Alg. 5.3 prediction (without rebalancing) and its estimated finish times.
  NegotiationParams p0 = p;
  p0.rebalance_at_start = false;
  Team plain(slaves, p0);
  ASSERT_TRUE(plain.start(tasks, slaves));
  std::vector<double> t0;
  for (auto& n : plain.negs)
    t0.push_back(n.estimateTime(slaves[n.self() == "slave1" ? 0 : 1].position, n.openTasks(),
                                std::nullopt, 1.0));
  const double makespan0 = std::max(t0[0], t0[1]);
  // 3 tasks each, 40+ m for the far one vs ~4 m for the near one: the plain split is poor.
  ASSERT_EQ(plain.negs[0].openTasks().size(), 3u);
  ASSERT_EQ(plain.negs[1].openTasks().size(), 3u);

  Team team(slaves, p, 0.3, 11);
  ASSERT_TRUE(team.start(tasks, slaves));
  double now = 0.0;
  for (int k = 0; k < 80; ++k) team.net.step(now += 0.1);
  expectFullAndAgreed(team.net, tasks);
  int reported = 0;
  for (auto& n : team.negs)
    while (n.handOverToIdle(std::nullopt, now)) ++reported;
  EXPECT_GE(reported, 1) << "the far slave's near task was not handed over";
  std::vector<double> t1;
  for (size_t i = 0; i < team.negs.size(); ++i)
    t1.push_back(
        team.negs[i].estimateTime(slaves[i].position, team.negs[i].openTasks(), std::nullopt, 1.0));
  const double makespan1 = std::max(t1[0], t1[1]);
  EXPECT_LT(makespan1, makespan0 - p.handover_gain);
  // Lower bound: the far pair alone needs 40 m + 1 m + 2 scans from x = 0.
  EXPECT_GE(makespan1, 41.0 + 2 * p.scan_time - 1e-9);
  // Both keep work, every task exactly once.
  size_t total = 0;
  for (auto& n : team.negs) {
    EXPECT_GE(n.openTasks().size(), 1u);
    total += n.openTasks().size();
  }
  EXPECT_EQ(total, tasks.size());

  // An even layout (two equal corridors, one slave at each entrance): nothing moves.
  std::vector<AllocTask> even;
  for (uint32_t i = 1; i <= 3; ++i) {
    even.push_back(AllocTask{i, {double(i), 0.0}, 0, double(i)});
    even.push_back(AllocTask{10 + i, {-double(i), 0.0}, 0, 10.0 + i});
  }
  Team eteam(slaves, p);
  ASSERT_TRUE(eteam.start(even, slaves));
  for (auto& n : eteam.negs) EXPECT_FALSE(n.hasUnreportedHandovers()) << n.self();
  for (auto& n : eteam.negs) EXPECT_EQ(n.openTasks().size(), 3u);
}

// BALANCED rule (ours), idle slave: the slave with the largest estimated remaining time hands
// the idle peer the part of its route that minimises the later of the two finish times. It
// must hand over when the idle peer is near the giver's spare tasks, and must not when the
// peer is so far that it would finish later than the giver does alone.
TEST(Negotiation, BalancedIdleHandoverOnlyWhenItLowersTheLaterFinish) {
  // Two slaves at x = 0; one task near (x = 1), three far (x = 20..22): Alg. 5.3 gives two
  // each. The slave with the near task or the fewer far ones ("a") finishes, then stands at
  // idle_at; the other ("b") is busy with the first task of its route.
  std::vector<AllocTask> tasks{{1, {1.0, 0.0}, 0, 1.0},
                               {2, {20.0, 0.0}, 0, 2.0},
                               {3, {21.0, 0.0}, 0, 3.0},
                               {4, {22.0, 0.0}, 0, 4.0}};
  std::vector<AllocSlave> slaves{{"slave1", {0.0, 0.0}, 1.0}, {"slave2", {0.0, 0.5}, 1.0}};
  NegotiationParams p = params();
  p.scan_time = 10.0;
  p.rebalance_at_start = false;  // the idle rule alone
  for (const Point2 idle_at : {Point2{21.0, 1.0}, Point2{-200.0, 0.0}}) {
    const bool near = idle_at.x > 0.0;
    Team team(slaves, p, 0.2, 3);
    ASSERT_TRUE(team.start(tasks, slaves));
    double now = 0.0;
    for (int k = 0; k < 40; ++k) team.net.step(now += 0.1);
    expectFullAndAgreed(team.net, tasks);
    // "a": the slave whose Alg. 5.3 list is estimated shorter.
    std::vector<double> est;
    for (size_t i = 0; i < 2; ++i)
      est.push_back(team.negs[i].estimateTime(slaves[i].position, team.negs[i].openTasks(),
                                              std::nullopt, 1.0));
    const size_t ia = est[0] <= est[1] ? 0 : 1, ib = 1 - ia;
    Negotiator& a = team.negs[ia];
    Negotiator& b = team.negs[ib];
    ASSERT_EQ(b.openTasks().size(), 2u);
    for (uint32_t id : a.openTasks()) a.markDone(id, now);
    a.setPosition(idle_at);
    b.setPeerPosition(a.self(), idle_at);
    for (int k = 0; k < 40; ++k) team.net.step(now += 0.1);
    const std::vector<uint32_t> route = orderRoute(slaves[ib].position, tasks, b.openTasks());
    const uint32_t busy = route.front();
    const double before = b.estimateTime(slaves[ib].position, b.openTasks(), busy, 1.0);
    // The idle slave has nothing to give; only b decides.
    EXPECT_FALSE(a.handOverToIdle(std::nullopt, now).has_value());
    const auto h = b.handOverToIdle(busy, now);
    if (!near) {
      EXPECT_FALSE(h.has_value()) << "a peer 200 m away would finish far later than b alone";
      EXPECT_EQ(b.openTasks().size(), 2u);
      continue;
    }
    ASSERT_TRUE(h.has_value()) << "the idle peer stands beside b's spare task";
    EXPECT_NE(h->task, busy) << "never the task it works on";
    EXPECT_EQ(h->to, a.self());
    for (int k = 0; k < 40; ++k) team.net.step(now += 0.1);
    expectFullAndAgreed(team.net, tasks);
    EXPECT_EQ(b.openTasks(), std::vector<uint32_t>{busy});
    EXPECT_EQ(a.openTasks(), std::vector<uint32_t>{h->task});
    const double after = std::max(b.estimateTime(slaves[ib].position, b.openTasks(), busy, 1.0),
                                  a.estimateTime(idle_at, a.openTasks(), std::nullopt, 1.0));
    EXPECT_LT(after, before - p.handover_gain);
    // b's lone remaining task is its current one: nothing more to give.
    EXPECT_FALSE(b.handOverToIdle(busy, now).has_value());
  }
}

// Issue 10 robustness (slave_agent retries): a slave that gives a task up hands it to the
// live peer with the lowest travel cost (not excluded); every slave agrees on the new owner
// under message loss; a task it does not own, or with every peer excluded, is not handed.
TEST(Negotiation, AGivenUpTaskIsHandedBackToTheNearestLivePeer) {
  std::vector<AllocTask> tasks;
  std::vector<AllocSlave> slaves;
  corridorInstance(&tasks, &slaves);
  Team team(slaves, params(), 0.2);
  auto& negs = team.negs;
  auto& net = team.net;
  ASSERT_TRUE(team.start(tasks, slaves));
  double now = 0.0;
  now = net.settle(now);
  ASSERT_FALSE(negs[0].openTasks().empty());
  ASSERT_FALSE(negs[1].openTasks().empty());
  const uint32_t id = negs[0].openTasks().front();
  EXPECT_FALSE(negs[0].handBack(negs[1].openTasks().front(), {}, now)) << "not slave1's task";
  Point2 place;
  for (const auto& t : tasks)
    if (t.id == id) place = t.place;
  negs[0].setPeerPosition("slave2", {place.x + 50.0, place.y});
  negs[0].setPeerPosition("slave3", {place.x + 1.0, place.y});
  const auto h = negs[0].handBack(id, {}, now);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->task, id);
  EXPECT_EQ(h->to, "slave3") << "the nearer live peer";
  for (int k = 0; k < 100; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  for (auto& n : negs) EXPECT_EQ(n.owner(id).value_or(""), "slave3") << n.self();
  // slave3 gives it up too; slave1 (which gave it up already) is excluded: slave2 gets it.
  const auto h2 = negs[2].handBack(id, {"slave1"}, now);
  ASSERT_TRUE(h2.has_value());
  EXPECT_EQ(h2->to, "slave2");
  for (int k = 0; k < 100; ++k) net.step(now += 0.1);
  expectFullAndAgreed(net, tasks);
  for (auto& n : negs) EXPECT_EQ(n.owner(id).value_or(""), "slave2") << n.self();
  // Nobody left to take it.
  EXPECT_FALSE(negs[1].handBack(id, {"slave1", "slave3"}, now));
  EXPECT_EQ(negs[1].owner(id).value_or(""), "slave2");
}
