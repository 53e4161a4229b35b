// Distributed strategy message layer (Alg. 5.3, 5.5.2 step 4): reservations acknowledged to
// every peer; with lost messages / lost acks and inconsistent views the team still ends with
// a full, conflict-free assignment that every slave agrees on; a down slave's open tasks are
// taken over.
#include <gtest/gtest.h>

#include <map>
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
  const NegotiationParams p = params();
  std::vector<Negotiator> negs;
  for (const auto& s : slaves) negs.emplace_back(s.name, p);
  Network net;
  for (size_t i = 0; i < negs.size(); ++i) {
    net.nodes[slaves[i].name] = &negs[i];
    ASSERT_TRUE(negs[i].start(tasks, slaves, 0.0));
  }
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
    NegotiationParams p = params();
    std::vector<Negotiator> negs;
    negs.reserve(slaves.size());
    for (const auto& s : slaves) negs.emplace_back(s.name, p);
    Network net;
    net.loss = 0.3;
    net.rng.seed(rep);
    for (size_t i = 0; i < negs.size(); ++i) {
      net.nodes[slaves[i].name] = &negs[i];
      // Each slave sees the others' positions with a few metres of error: the predictions
      // differ, so some tasks are claimed twice and some by nobody.
      std::vector<AllocSlave> view = slaves;
      for (size_t j = 0; j < view.size(); ++j)
        if (j != i) view[j].position = {view[j].position.x + jitter(rng),
                                        view[j].position.y + jitter(rng)};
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
  const NegotiationParams p = params();
  std::vector<Negotiator> negs;
  for (const auto& s : slaves) negs.emplace_back(s.name, p);
  Network net;
  net.loss = 0.2;
  for (size_t i = 0; i < negs.size(); ++i) {
    net.nodes[slaves[i].name] = &negs[i];
    ASSERT_TRUE(negs[i].start(tasks, slaves, 0.0));
  }
  double now = 0.0;
  for (int k = 0; k < 50; ++k) net.step(now += 0.1);
  // Every slave scans two of its tasks, then slave2 dies.
  for (auto& n : negs) {
    const auto open = n.openTasks();
    ASSERT_GE(open.size(), 2u);
    n.markDone(open[0], now);
    n.markDone(open[1], now);
  }
  for (int k = 0; k < 50; ++k) net.step(now += 0.1);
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
  std::vector<Negotiator> negs;
  for (const auto& s : slaves) negs.emplace_back(s.name, p);
  Network net;
  net.loss = 0.25;
  for (size_t i = 0; i < negs.size(); ++i) {
    net.nodes[slaves[i].name] = &negs[i];
    ASSERT_TRUE(negs[i].startWithList(tasks, slaves, c.lists[i], 0.0));
  }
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
  const NegotiationParams p = params();
  std::vector<Negotiator> negs;
  for (const auto& s : slaves) negs.emplace_back(s.name, p);
  Network net;
  for (size_t i = 0; i < negs.size(); ++i) {
    net.nodes[slaves[i].name] = &negs[i];
    ASSERT_TRUE(negs[i].start(first, slaves, 0.0));
  }
  double now = 0.0;
  for (int k = 0; k < 20; ++k) net.step(now += 0.1);
  for (auto& n : negs) n.markDone(n.openTasks().front(), now);  // 3 of 9 done
  for (int k = 0; k < 20; ++k) net.step(now += 0.1);
  // The master found 11 more places: the whole list again.
  for (size_t i = 0; i < negs.size(); ++i) ASSERT_TRUE(negs[i].start(tasks, slaves, now));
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
