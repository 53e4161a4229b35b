// The ROS-free protocol core (client endpoints + two linked responders) over a fault injector
// transport: loss, duplication, reordering and delay, for many seeds. Every message must be
// delivered exactly once and in order per (source, destination), or be reported failed after
// its destination was declared down; none may be lost silently.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <queue>
#include <random>
#include <set>

#include "coop_mapping/protocol/endpoint.h"
#include "coop_mapping/protocol/responder.h"

namespace p = coop_mapping::protocol;

namespace {

constexpr int64_t kMs = 1'000'000;

struct Faults {
  double loss = 0.0;
  double duplicate = 0.0;
  int64_t max_delay = 0;  ///< uniform extra delay 0..max: reorders packets
};

/// Fault-injecting network between named hops; cut() makes a hop unreachable both ways.
class FaultNet {
 public:
  FaultNet(uint32_t seed, Faults f) : rng_(seed), f_(f) {}
  struct Port : p::Transport {
    FaultNet* net;
    void send(const std::string& to, p::Packet packet) override {
      net->post(to, std::move(packet));
    }
  };
  p::Transport* port() {
    ports_.push_back(std::make_unique<Port>());
    ports_.back()->net = this;
    return ports_.back().get();
  }
  void post(const std::string& to, p::Packet packet) {
    ++packets_;
    if (cut_.count(to) || cut_.count(packet.sender)) return;
    std::uniform_real_distribution<double> u(0, 1);
    if (u(rng_) < f_.loss) return;
    const int copies = u(rng_) < f_.duplicate ? 2 : 1;
    for (int c = 0; c < copies; ++c) {
      const int64_t delay =
          100'000 + (f_.max_delay > 0 ? static_cast<int64_t>(rng_() % f_.max_delay) : 0);
      q_.push(Event{now_ + delay, order_++, to, packet});
    }
  }
  void cut(const std::string& hop, bool on) {
    if (on) {
      cut_.insert(hop);
    } else {
      cut_.erase(hop);
    }
  }
  // Deliveries due at or before t, in time order.
  template <typename Fn>
  void deliverUntil(int64_t t, Fn&& fn) {
    while (!q_.empty() && q_.top().at <= t) {
      Event e = q_.top();
      q_.pop();
      now_ = e.at;
      if (cut_.count(e.to) || cut_.count(e.packet.sender)) continue;
      fn(e.to, e.packet);
    }
    now_ = t;
  }
  int64_t now() const { return now_; }
  std::mt19937& rng() { return rng_; }
  uint64_t packets() const { return packets_; }

 private:
  struct Event {
    int64_t at;
    uint64_t order;
    std::string to;
    p::Packet packet;
    bool operator>(const Event& o) const { return at != o.at ? at > o.at : order > o.order; }
  };
  std::mt19937 rng_;
  Faults f_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> q_;
  std::vector<std::unique_ptr<Port>> ports_;
  std::set<std::string> cut_;
  int64_t now_ = 0;
  uint64_t order_ = 0;
  uint64_t packets_ = 0;
};

struct Record {
  std::vector<uint64_t> delivered;  // sequences in delivery order
  std::set<uint64_t> sent;
  std::set<uint64_t> failed;
};

/// Two teams: team1 {master1, slave1, slave2}, team2 {master2, slave3}, linked responders.
class World {
 public:
  World(uint32_t seed, Faults f, int64_t ttl = 30'000 * kMs) : net(seed, f) {
    p::LinkConfig link;
    link.reply_timeout_ns = 100 * kMs;
    link.backoff_max_ns = 800 * kMs;
    link.window = 16;
    link.chunk_bytes = 64;  // small chunks: maps are split into many DATA frames
    auto rcfg = [&](const std::string& name, std::vector<std::string> robots,
                    const std::string& peer) {
      p::ResponderConfig c;
      c.name = name;
      c.robots = std::move(robots);
      c.peer = peer;
      c.verify_period_ns = 200 * kMs;
      c.down_timeout_ns = 2000 * kMs;
      c.message_ttl_ns = ttl;
      c.queue_bound = 100000;
      c.link = link;
      return c;
    };
    responders["team1"] = std::make_unique<p::Responder>(
        rcfg("team1", {"master1", "slave1", "slave2"}, "team2"), net.port());
    responders["team2"] =
        std::make_unique<p::Responder>(rcfg("team2", {"master2", "slave3"}, "team1"), net.port());
    for (auto [robot, team] :
         std::vector<std::pair<std::string, std::string>>{{"master1", "team1"},
                                                          {"slave1", "team1"},
                                                          {"slave2", "team1"},
                                                          {"master2", "team2"},
                                                          {"slave3", "team2"}}) {
      p::EndpointConfig c;
      c.self = robot;
      c.responder = team;
      c.link = link;
      c.session = 1000 + endpoints.size();
      auto ep = std::make_unique<p::Endpoint>(c, net.port());
      const std::string self = robot;
      ep->onDeliver([this, self](const p::Message& m) {
        Record& r = streams[{m.source, self}];
        r.delivered.push_back(m.sequence);
        // Payload integrity: byte i of message seq is (seq + i) mod 251.
        for (size_t i = 0; i < m.payload.size(); ++i) {
          if (m.payload[i] != static_cast<uint8_t>((m.sequence + i) % 251)) ++corrupt;
        }
      });
      ep->onFailed([this, self](const std::string& dst, uint64_t seq, const std::string& why) {
        streams[{self, dst}].failed.insert(seq);
        last_failure = why;
      });
      endpoints[robot] = std::move(ep);
    }
    robots = {"master1", "slave1", "slave2", "master2", "slave3"};
  }

  void step(int64_t t) {
    net.deliverUntil(t, [&](const std::string& to, const p::Packet& pk) {
      if (auto it = responders.find(to); it != responders.end()) {
        it->second->onPacket(pk, net.now());
        it->second->flush();
      } else if (auto e = endpoints.find(to); e != endpoints.end()) {
        e->second->onPacket(pk, net.now());
        e->second->flush();
      }
    });
    if (t % (10 * kMs) == 0) {
      for (auto& kv : responders) {
        if (!down.count(kv.first)) {
          kv.second->tick(t);
          kv.second->flush();
        }
      }
      for (auto& kv : endpoints) {
        kv.second->tick(t);
        kv.second->flush();
      }
    }
  }

  void sendRandom(int64_t t) {
    auto& rng = net.rng();
    const std::string src = robots[rng() % robots.size()];
    std::string dst = robots[rng() % robots.size()];
    if (dst == src) return;
    const bool map = rng() % 4 == 0;
    const uint64_t next_seq =
        streams[{src, dst}].sent.empty() ? 1 : *streams[{src, dst}].sent.rbegin() + 1;
    std::vector<uint8_t> payload(map ? 50 + rng() % 400 : 24);
    for (size_t i = 0; i < payload.size(); ++i)
      payload[i] = static_cast<uint8_t>((next_seq + i) % 251);
    std::string err;
    auto seq = endpoints[src]->send(dst, map ? p::DataKind::MAP : p::DataKind::POSITION,
                                    static_cast<uint8_t>(rng() % 4), payload, t, &err);
    ASSERT_TRUE(seq.has_value()) << err;
    ASSERT_EQ(*seq, next_seq);
    streams[{src, dst}].sent.insert(*seq);
  }

  /// Checks exactly-once, in-order delivery; returns the number of messages not yet settled.
  size_t check(bool final_check, const std::string& held_by = "",
               const std::string& isolated = "") {
    size_t unsettled = 0;
    for (auto& [key, r] : streams) {
      if (key.first == held_by) continue;  // an isolated robot still holds what it sent
      if (key.second == isolated) {
        // Received and acknowledged before the cut but waiting in the isolated robot's
        // reorder buffer for an earlier message that was given up: released on reconnection.
        size_t open = 0;
        for (uint64_t s : r.sent)
          open += !r.failed.count(s) && !std::count(r.delivered.begin(), r.delivered.end(), s);
        isolated_open += open;
        continue;
      }
      for (size_t i = 1; i < r.delivered.size(); ++i) {
        EXPECT_LT(r.delivered[i - 1], r.delivered[i])
            << key.first << "->" << key.second << " out of order or duplicated";
      }
      std::set<uint64_t> got(r.delivered.begin(), r.delivered.end());
      EXPECT_EQ(got.size(), r.delivered.size())
          << "duplicate delivery " << key.first << "->" << key.second;
      for (uint64_t s : r.sent) {
        if (!got.count(s) && !r.failed.count(s)) ++unsettled;
        if (final_check && !got.count(s) && !r.failed.count(s)) {
          std::string d;
          for (auto x : r.delivered) d += std::to_string(x) + " ";
          std::string fl;
          for (auto x : r.failed) fl += std::to_string(x) + " ";
          ADD_FAILURE() << "message " << key.first << "->" << key.second << " #" << s
                        << " silently lost; delivered: " << d << " failed: " << fl;
        }
      }
      for (uint64_t s : got) EXPECT_TRUE(r.sent.count(s)) << "delivered a message never sent";
    }
    return unsettled;
  }

  FaultNet net;
  std::map<std::string, std::unique_ptr<p::Responder>> responders;
  std::map<std::string, std::unique_ptr<p::Endpoint>> endpoints;
  std::vector<std::string> robots;
  std::map<std::pair<std::string, std::string>, Record> streams;
  std::set<std::string> down;
  size_t isolated_open = 0;
  size_t corrupt = 0;
  std::string last_failure;
};

size_t delivered(const World& w) {
  size_t n = 0;
  for (const auto& kv : w.streams) n += kv.second.delivered.size();
  return n;
}
size_t failedCount(const World& w) {
  size_t n = 0;
  for (const auto& kv : w.streams) n += kv.second.failed.size();
  return n;
}
size_t sentCount(const World& w) {
  size_t n = 0;
  for (const auto& kv : w.streams) n += kv.second.sent.size();
  return n;
}

}  // namespace

TEST(ProtocolFaults, ExactlyOnceInOrderUnderLossDuplicationReordering) {
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    World w(seed, Faults{0.2, 0.1, 30 * kMs});
    int64_t t = 0;
    // 8 s of random traffic (about 400 messages), then up to 60 s to settle.
    for (; t < 8000 * kMs; t += kMs) {
      if (t > 500 * kMs && t % (20 * kMs) == 0) w.sendRandom(t);
      w.step(t);
    }
    for (; t < 68000 * kMs && w.check(false) > 0; t += kMs) w.step(t);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(w.check(true), 0u);
    EXPECT_EQ(failedCount(w), 0u) << "nobody was down, yet: " << w.last_failure;
    EXPECT_EQ(delivered(w), sentCount(w));
    EXPECT_EQ(w.corrupt, 0u);
    EXPECT_GT(sentCount(w), 250u);
    // The faults really happened and were handled.
    uint64_t dups = 0, resched = 0;
    for (auto& kv : w.responders) {
      dups += kv.second->metrics().duplicates;
      resched += kv.second->metrics().rescheduled;
    }
    EXPECT_GT(dups, 0u);
    EXPECT_GT(resched, 0u);
    if (HasFailure()) break;
  }
}

TEST(ProtocolFaults, TemporaryCutDelaysButLosesNothing) {
  for (uint32_t seed = 100; seed < 110; ++seed) {
    World w(seed, Faults{0.05, 0.05, 10 * kMs});
    int64_t t = 0;
    for (; t < 12000 * kMs; t += kMs) {
      if (t == 2000 * kMs) w.net.cut("slave2", true);  // 6 s: declared down (timeout 2 s)
      if (t == 8000 * kMs) w.net.cut("slave2", false);
      if (t > 500 * kMs && t < 10000 * kMs && t % (20 * kMs) == 0) w.sendRandom(t);
      w.step(t);
    }
    for (; t < 70000 * kMs && w.check(false) > 0; t += kMs) w.step(t);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(w.check(true), 0u);
    EXPECT_EQ(failedCount(w), 0u) << w.last_failure;
    EXPECT_EQ(delivered(w), sentCount(w));
    bool slave2_up = false;
    for (const auto& r : w.responders["team1"]->status()) {
      if (r.name == "slave2") slave2_up = r.up;
    }
    EXPECT_TRUE(slave2_up);
    if (HasFailure()) break;
  }
}

TEST(ProtocolFaults, PermanentCutIsDeclaredDownAndReported) {
  for (uint32_t seed = 200; seed < 210; ++seed) {
    World w(seed, Faults{0.1, 0.05, 10 * kMs}, /*ttl=*/5000 * kMs);
    int64_t t = 0;
    int64_t declared_down = -1;
    const int64_t cut_at = 3000 * kMs;
    for (; t < 25000 * kMs; t += kMs) {
      if (t == cut_at) w.net.cut("slave3", true);
      if (t > 500 * kMs && t < 8000 * kMs && t % (20 * kMs) == 0) w.sendRandom(t);
      w.step(t);
      if (declared_down < 0 && t > cut_at) {
        // team1 sees it through the linked responder's R_VERIFY.
        for (const auto& r : w.responders["team1"]->status()) {
          if (r.name == "slave3" && !r.up) declared_down = t;
        }
      }
    }
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_GT(declared_down, 0);
    // down_timeout 2 s + one VERIFY period to reach the other team.
    EXPECT_LE(declared_down - cut_at, 2000 * kMs + 400 * kMs);
    EXPECT_EQ(w.check(true, "slave3", "slave3"), 0u);
    EXPECT_LE(w.isolated_open, w.endpoints["slave3"]->buffered());
    EXPECT_GT(w.endpoints["slave3"]->pending(), 0u);
    // Messages to slave3 after the cut are reported failed, the others all arrive.
    size_t failed_to_slave3 = 0;
    for (const auto& [key, r] : w.streams) {
      if (key.second == "slave3") {
        failed_to_slave3 += r.failed.size();
      } else if (key.first != "slave3") {  // what slave3 sends after the cut stays with it
        EXPECT_TRUE(r.failed.empty()) << key.first << "->" << key.second;
        EXPECT_EQ(r.delivered.size(), r.sent.size()) << key.first << "->" << key.second;
      }
    }
    EXPECT_GT(failed_to_slave3, 0u);
    EXPECT_NE(w.last_failure.find("slave3' is down"), std::string::npos) << w.last_failure;
    if (HasFailure()) break;
  }
}

TEST(ProtocolFaults, FullQueueAnswersErrorAndStreamGoesOn) {
  FaultNet net(7, Faults{});
  p::ResponderConfig c;
  c.name = "team1";
  c.robots = {"master1", "slave1"};
  c.queue_bound = 5;
  p::Responder r(c, net.port());
  p::EndpointConfig ec;
  ec.self = "master1";
  ec.session = 1;
  p::Endpoint m(ec, net.port());
  ec.self = "slave1";
  ec.session = 2;
  p::Endpoint s(ec, net.port());
  std::vector<uint64_t> got;
  std::vector<std::string> errors;
  s.onDeliver([&](const p::Message& msg) { got.push_back(msg.sequence); });
  m.onFailed([&](const std::string&, uint64_t seq, const std::string& why) {
    errors.push_back(std::to_string(seq) + " " + why);
  });
  bool slave_answers = false;
  auto run = [&](int64_t from, int64_t to) {
    for (int64_t t = from; t < to; t += kMs) {
      net.deliverUntil(t, [&](const std::string& hop, const p::Packet& pk) {
        if (hop == "team1") r.onPacket(pk, t), r.flush();
        if (hop == "master1") m.onPacket(pk, t), m.flush();
        if (hop == "slave1" && slave_answers) s.onPacket(pk, t), s.flush();
      });
      if (t % (10 * kMs) == 0) {
        r.tick(t), r.flush(), m.tick(t), m.flush();
        if (slave_answers) s.tick(t), s.flush();
      }
    }
  };
  // slave1 silent: the responder can hold only 5 messages for it.
  for (int i = 0; i < 8; ++i) {
    std::string err;
    ASSERT_TRUE(m.send("slave1", p::DataKind::POSITION, 0, {1, 2, 3}, 0, &err)) << err;
  }
  run(0, 1000 * kMs);
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_NE(errors[0].find("queue for 'slave1' is full (5 messages)"), std::string::npos)
      << errors[0];
  EXPECT_EQ(r.metrics().rejected, 3u);
  slave_answers = true;
  run(1000 * kMs, 5000 * kMs);
  EXPECT_EQ(got, (std::vector<uint64_t>{1, 2, 3, 4, 5}));
  // The stream goes on after the refused sequences 6..8.
  std::string err;
  ASSERT_TRUE(m.send("slave1", p::DataKind::POSITION, 0, {9}, 5000 * kMs, &err));
  run(5000 * kMs, 6000 * kMs);
  EXPECT_EQ(got.back(), 9u);
}

// The coordinator's /diagnostics summary (assessHealth): OK, WARN for a robot or the peer
// down, a deep queue or lost messages, ERROR for a full queue (new messages refused).
TEST(ResponderHealth, LevelsAndMessages) {
  p::ResponderMetrics m;
  std::vector<p::RobotState> robots(2);
  robots[0].name = "master1";
  robots[0].up = true;
  robots[1].name = "slave1";
  robots[1].up = true;
  m.queues = {{"master1", 3}, {"slave1", 0}};
  auto h = p::assessHealth(m, robots, 1000, true, true);
  EXPECT_EQ(h.level, 0);
  EXPECT_EQ(h.message, "2 robots up, deepest queue 3");

  robots[1].up = false;
  h = p::assessHealth(m, robots, 1000, true, false);
  EXPECT_EQ(h.level, 1);
  EXPECT_EQ(h.message, "down: slave1, peer responder down");

  robots[1].up = true;
  m.queues = {{"master1", 800}};
  m.lost = 4;
  h = p::assessHealth(m, robots, 1000, false, false);  // no peer configured: not "down"
  EXPECT_EQ(h.level, 1);
  EXPECT_EQ(h.message, "queue >= 80 % of 1000 to master1, 4 messages lost (destination down)");

  m.queues = {{"master1", 1000}, {"slave1", 900}};
  m.lost = 0;
  h = p::assessHealth(m, robots, 1000, false, false);
  EXPECT_EQ(h.level, 2);
  EXPECT_EQ(h.message, "queue full (messages refused) to master1, queue >= 80 % of 1000 to slave1");

  // No robots, no queues: OK with zeros (a responder before its members register).
  h = p::assessHealth(p::ResponderMetrics{}, {}, 1000, false, false);
  EXPECT_EQ(h.level, 0);
  EXPECT_EQ(h.message, "0 robots up, deepest queue 0");
}
