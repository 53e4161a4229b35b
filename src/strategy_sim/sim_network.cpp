// Simulated network over the responder protocol core (thesis 5.2.2): see sim_network.h.
#include "coop_mapping/strategy_sim/sim_network.h"

#include <cmath>
#include <cstring>

namespace coop_mapping {
namespace strategy_sim {

namespace p = coop_mapping::protocol;
namespace ex = coop_mapping::exploration;

struct SimNetwork::Port : p::Transport {
  SimNetwork* net = nullptr;
  void send(const std::string& to, p::Packet packet) override { net->post(to, std::move(packet)); }
};

SimNetwork::SimNetwork(const std::vector<std::string>& robots, const NetworkConfig& config)
    : cfg_(config), rng_(config.seed ^ 0x5eedu) {
  p::LinkConfig link;
  // Timeouts a few round trips of the simulated hop (4 x latency per handshake).
  link.reply_timeout_ns = std::max<int64_t>(50'000'000, ns(8.0 * cfg_.latency_s));
  link.backoff_max_ns = 1'000'000'000;
  link.window = 64;
  auto port = [&]() {
    ports_.push_back(std::make_unique<Port>());
    ports_.back()->net = this;
    return ports_.back().get();
  };
  for (size_t i = 0; i < robots.size(); ++i) {
    const std::string team = "team" + std::to_string(i + 1);
    p::ResponderConfig rc;
    rc.name = team;
    rc.robots = {robots[i]};
    // Two masters: their responders are linked (master-to-master traffic crosses, 5.2.2).
    if (robots.size() == 2) {
      rc.peer = "team" + std::to_string(2 - i);
      rc.peer_robots = {robots[1 - i]};
    }
    rc.verify_period_ns = 500'000'000;
    rc.down_timeout_ns = 10'000'000'000;  // generous: a lossy link must not declare a robot down
    rc.message_ttl_ns = 600'000'000'000;
    rc.queue_bound = 100000;
    rc.link = link;
    responders_[team] = std::make_unique<p::Responder>(rc, port());
    p::EndpointConfig ec;
    ec.self = robots[i];
    ec.responder = team;
    ec.link = link;
    ec.session = 1000 + i;  // fixed: deterministic runs (0 would draw at random)
    ec.queue_bound = 100000;
    auto ep = std::make_unique<p::Endpoint>(ec, port());
    const std::string self = robots[i];
    ep->onDeliver([this, self](const p::Message& m) {
      ++stats_.messages_delivered;
      auto it = sent_at_.find({m.source, m.sequence});
      if (it != sent_at_.end()) {
        const double lat = now_ - it->second;
        latency_sum_ += lat;
        stats_.latency_max_s = std::max(stats_.latency_max_s, lat);
        stats_.latency_mean_s = latency_sum_ / static_cast<double>(stats_.messages_delivered);
        sent_at_.erase(it);
      }
      if (deliver_) deliver_(self, m, now_);
    });
    ep->onFailed(
        [this](const std::string&, uint64_t, const std::string&) { ++stats_.messages_failed; });
    endpoints_[self] = std::move(ep);
  }
}

SimNetwork::~SimNetwork() = default;

bool SimNetwork::send(const std::string& from, const std::string& to, p::DataKind kind,
                      uint8_t id_type, std::vector<uint8_t> payload, double t, std::string* error) {
  advanceTo(t);
  auto it = endpoints_.find(from);
  if (it == endpoints_.end()) {
    if (error) *error = "unknown sender " + from;
    return false;
  }
  const size_t bytes = payload.size();
  auto seq = it->second->send(to, kind, id_type, std::move(payload), ns(now_), error);
  if (!seq) return false;
  ++stats_.messages_sent;
  stats_.payload_bytes += bytes;
  // One stream per (source, destination): with two masters the key (source, seq) is unique.
  sent_at_[{from, *seq}] = now_;
  it->second->flush();
  return true;
}

void SimNetwork::post(const std::string& to, p::Packet packet) {
  ++stats_.packets;
  if (cfg_.loss > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < cfg_.loss) {
    ++stats_.packets_lost;
    return;
  }
  queue_.push(Pending{now_ + cfg_.latency_s, order_++, to, std::move(packet)});
}

void SimNetwork::flushAll() {
  for (auto& kv : responders_) kv.second->flush();
  for (auto& kv : endpoints_) kv.second->flush();
}

void SimNetwork::advanceTo(double t) {
  while (true) {
    const double next_packet = queue_.empty() ? INFINITY : queue_.top().at;
    const double next = std::min(next_packet, next_tick_);
    if (next > t) break;
    now_ = std::max(now_, next);
    if (next_packet <= next_tick_) {
      Pending pk = queue_.top();
      queue_.pop();
      if (auto r = responders_.find(pk.to); r != responders_.end()) {
        r->second->onPacket(pk.packet, ns(now_));
      } else if (auto e = endpoints_.find(pk.to); e != endpoints_.end()) {
        e->second->onPacket(pk.packet, ns(now_));
      }
    } else {
      for (auto& kv : responders_) kv.second->tick(ns(now_));
      for (auto& kv : endpoints_) kv.second->tick(ns(now_));
      next_tick_ += cfg_.tick_s;
    }
    flushAll();
  }
  now_ = std::max(now_, t);
}

// ---------------------------------------------------------------- payload codecs
namespace {
class Writer {
 public:
  void u8(uint8_t v) { b_.push_back(v); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    for (int i = 0; i < 8; ++i) b_.push_back(static_cast<uint8_t>(u >> (8 * i)));
  }
  void f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  std::vector<uint8_t> take() { return std::move(b_); }

 private:
  std::vector<uint8_t> b_;
};

class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& b) : b_(b) {}
  bool u8(uint8_t* v) {
    if (pos_ + 1 > b_.size()) return false;
    *v = b_[pos_++];
    return true;
  }
  bool u32(uint32_t* v) {
    if (pos_ + 4 > b_.size()) return false;
    *v = 0;
    for (int i = 0; i < 4; ++i) *v |= static_cast<uint32_t>(b_[pos_++]) << (8 * i);
    return true;
  }
  bool f64(double* v) {
    if (pos_ + 8 > b_.size()) return false;
    uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u |= static_cast<uint64_t>(b_[pos_++]) << (8 * i);
    std::memcpy(v, &u, 8);
    return std::isfinite(*v);
  }
  bool f32(float* v) {
    uint32_t u;
    if (!u32(&u)) return false;
    std::memcpy(v, &u, 4);
    return std::isfinite(*v);
  }
  bool done() const { return pos_ == b_.size(); }
  size_t left() const { return b_.size() - pos_; }

 private:
  const std::vector<uint8_t>& b_;
  size_t pos_ = 0;
};
constexpr uint8_t kAckVersion = 1;
}  // namespace

std::vector<uint8_t> encodeAcknowledgement(const Acknowledgement& a) {
  Writer w;
  w.u8(kAckVersion);
  w.u8(a.has_target ? 1 : 0);
  w.f64(a.target.x);
  w.f64(a.target.y);
  w.u32(static_cast<uint32_t>(a.events.size()));
  for (const auto& e : a.events) {
    w.u8(static_cast<uint8_t>(e.type));
    w.u32(static_cast<uint32_t>(e.subarea + 1));  // 0 = none
    w.f64(e.position.x);
    w.f64(e.position.y);
    w.f64(e.time);
  }
  return w.take();
}

std::optional<Acknowledgement> decodeAcknowledgement(const std::vector<uint8_t>& bytes,
                                                     const std::string& robot) {
  Reader r(bytes);
  Acknowledgement a;
  uint8_t version = 0, has = 0;
  uint32_t n = 0;
  if (!r.u8(&version) || version != kAckVersion || !r.u8(&has) || has > 1 || !r.f64(&a.target.x) ||
      !r.f64(&a.target.y) || !r.u32(&n) || n > r.left() / 29)
    return std::nullopt;
  a.has_target = has != 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint8_t type = 0;
    uint32_t sub = 0;
    ex::StrategyEvent e;
    if (!r.u8(&type) || type > static_cast<uint8_t>(ex::StrategyEventType::ROBOT_DOWN) ||
        !r.u32(&sub) || !r.f64(&e.position.x) || !r.f64(&e.position.y) || !r.f64(&e.time))
      return std::nullopt;
    e.type = static_cast<ex::StrategyEventType>(type);
    e.subarea = static_cast<int>(sub) - 1;
    e.robot = robot;  // the sender: events are only ever about their source robot
    a.events.push_back(e);
  }
  if (!r.done()) return std::nullopt;
  return a;
}

std::vector<uint8_t> encodePose(const ex::Pose2D& pose) {
  Writer w;
  w.f64(pose.x);
  w.f64(pose.y);
  w.f64(pose.theta);
  return w.take();
}

std::optional<ex::Pose2D> decodePose(const std::vector<uint8_t>& bytes) {
  Reader r(bytes);
  ex::Pose2D p;
  if (!r.f64(&p.x) || !r.f64(&p.y) || !r.f64(&p.theta) || !r.done()) return std::nullopt;
  return p;
}

std::vector<uint8_t> encodeEdgeMap(const ex::EdgeMapData& m) {
  // All in double: float32 end points moved rays parallel to a grid line into the next
  // column, leaving a column of cells unknown at the receiver (phantom frontiers).
  Writer w;
  w.f64(m.scan_pose.x);
  w.f64(m.scan_pose.y);
  w.f64(m.scan_pose.theta);
  w.f32(static_cast<float>(m.sensor_range));
  w.u32(static_cast<uint32_t>(m.obstacles.size()));
  w.u32(static_cast<uint32_t>(m.free_ends.size()));
  for (const auto& q : m.obstacles) {
    w.f64(q.x);
    w.f64(q.y);
  }
  for (const auto& q : m.free_ends) {
    w.f64(q.x);
    w.f64(q.y);
  }
  return w.take();
}

std::optional<ex::EdgeMapData> decodeEdgeMap(const std::vector<uint8_t>& bytes) {
  Reader r(bytes);
  ex::EdgeMapData m;
  float range = 0.0f;
  uint32_t no = 0, nf = 0;
  if (!r.f64(&m.scan_pose.x) || !r.f64(&m.scan_pose.y) || !r.f64(&m.scan_pose.theta) ||
      !r.f32(&range) || !r.u32(&no) || !r.u32(&nf) ||
      static_cast<uint64_t>(no) + nf != r.left() / 16 || r.left() % 16 != 0)
    return std::nullopt;
  m.sensor_range = range;
  auto read = [&](uint32_t n, std::vector<ex::Point2D>* out) {
    out->reserve(n);
    for (uint32_t i = 0; i < n; ++i) {
      double x = 0.0, y = 0.0;
      if (!r.f64(&x) || !r.f64(&y)) return false;
      out->push_back(ex::Point2D{x, y});
    }
    return true;
  };
  if (!read(no, &m.obstacles) || !read(nf, &m.free_ends) || !r.done()) return std::nullopt;
  return m;
}

}  // namespace strategy_sim
}  // namespace coop_mapping
