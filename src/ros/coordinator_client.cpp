#include "coop_mapping/ros/coordinator_client.h"

#include <ros/callback_queue.h>

#include <mutex>
#include <vector>

#include "coop_mapping/protocol/endpoint.h"
#include "coop_mapping/ros/coordinator_conversions.h"

namespace coop_mapping {
namespace p = protocol;

namespace {
std::string absoluteNs(const std::string& ns) {
  std::string s = ns.empty() ? "/team1" : ns;
  if (s.front() != '/') s = "/" + s;
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}
std::string lastElement(const std::string& ns) { return ns.substr(ns.rfind('/') + 1); }
}  // namespace

struct CoordinatorClient::Impl : public p::Transport {
  ros::NodeHandle nh;
  std::string self;
  std::string ns;
  mutable std::mutex mu;
  std::unique_ptr<p::Endpoint> endpoint;
  ros::Publisher pub;
  ros::Subscriber sub;
  ros::Subscriber status_sub;
  ros::SteadyTimer timer;
  std::unique_ptr<DeferredCall> flusher;

  PositionCallback on_position;
  EdgeMapCallback on_edge;
  GridCallback on_grid;
  FeatureMapCallback on_feature;
  ScanCallback on_scan;
  TeamStatusCallback on_status;
  FailureCallback on_failed;
  TeamStatus status;
  bool have_status = false;

  // Collected under the lock, handed to the user's callbacks after it is released (a callback
  // may send).
  std::vector<p::Message> delivered;
  struct Failure {
    std::string destination;
    uint64_t sequence;
    std::string reason;
  };
  std::vector<Failure> failures;

  void send(const std::string& /*to*/, p::Packet packet) override {
    pub.publish(toMsg(std::move(packet)));
  }

  void flushNow() {
    std::lock_guard<std::mutex> lock(mu);
    endpoint->flush();
  }

  void onPacket(const boost::shared_ptr<ProtocolPacket>& msg) {
    {
      p::Packet packet = fromMsg(std::move(*msg));
      std::lock_guard<std::mutex> lock(mu);
      endpoint->onPacket(packet, steadyNowNs());
    }
    flusher->request();
    dispatch();
  }

  void onTimer(const ros::SteadyTimerEvent&) {
    {
      std::lock_guard<std::mutex> lock(mu);
      endpoint->tick(steadyNowNs());
      endpoint->flush();
    }
    dispatch();
  }

  void onTeamStatus(const TeamStatus::ConstPtr& msg) {
    TeamStatusCallback cb;
    {
      std::lock_guard<std::mutex> lock(mu);
      status = *msg;
      have_status = true;
      cb = on_status;
    }
    if (cb) cb(*msg);
  }

  template <typename T, typename Cb>
  void deliverAs(const p::Message& m, const Cb& cb, const char* type) {
    T out;
    std::string err;
    if (!deserializePayload(m.payload, &out, &err)) {
      ROS_ERROR("coordinator client %s: dropped %s #%lu from %s: %s", self.c_str(), type,
                static_cast<unsigned long>(m.sequence), m.source.c_str(), err.c_str());
      return;
    }
    if (cb) cb(m.source, out);
  }

  void dispatch() {
    std::vector<p::Message> msgs;
    std::vector<Failure> fails;
    {
      std::lock_guard<std::mutex> lock(mu);
      msgs.swap(delivered);
      fails.swap(failures);
    }
    for (const p::Message& m : msgs) {
      if (m.kind == p::DataKind::POSITION) {
        Position pos;
        std::string err;
        if (!deserializePayload(m.payload, &pos, &err)) {
          ROS_ERROR("coordinator client %s: dropped position from %s: %s", self.c_str(),
                    m.source.c_str(), err.c_str());
          continue;
        }
        if (on_position) on_position(m.source, static_cast<p::PositionId>(m.id_type), pos);
        continue;
      }
      switch (static_cast<p::MapId>(m.id_type)) {
        case p::MapId::EDGE:
          deliverAs<EdgeMap>(m, on_edge, "edge map");
          break;
        case p::MapId::OCCUPANCY_GRID:
          deliverAs<nav_msgs::OccupancyGrid>(m, on_grid, "grid");
          break;
        case p::MapId::FEATURE:
          deliverAs<FeatureMap>(m, on_feature, "feature map");
          break;
        case p::MapId::RANGE_IMAGE:
          deliverAs<ScanResult>(m, on_scan, "range image");
          break;
      }
    }
    for (const Failure& f : fails) {
      if (on_failed) {
        on_failed(f.destination, f.sequence, f.reason);
      } else {
        ROS_WARN("coordinator client %s: message #%lu to %s failed: %s", self.c_str(),
                 static_cast<unsigned long>(f.sequence), f.destination.c_str(), f.reason.c_str());
      }
    }
  }

  template <typename T>
  bool sendMessage(const std::string& dst, p::DataKind kind, uint8_t id, const T& msg,
                   std::string* error) {
    // The sender checks the typed message (no deserialization); the responder checks bytes.
    if (auto why = checkMessage(msg)) {
      if (error) *error = *why;
      ROS_WARN("coordinator client %s: refused %s to %s: %s", self.c_str(),
               p::idTypeName(kind, id).c_str(), dst.c_str(), why->c_str());
      return false;
    }
    std::vector<uint8_t> bytes = serializePayload(msg);
    std::string err;
    bool ok = false;
    {
      std::lock_guard<std::mutex> lock(mu);
      ok = endpoint->send(dst, kind, id, std::move(bytes), steadyNowNs(), &err).has_value();
    }
    if (!ok) {
      if (error) *error = err;
      ROS_WARN("coordinator client %s: refused %s to %s: %s", self.c_str(),
               p::idTypeName(kind, id).c_str(), dst.c_str(), err.c_str());
      return false;
    }
    flusher->request();
    return true;
  }
};

CoordinatorClient::CoordinatorClient(ros::NodeHandle nh, const std::string& self,
                                     const std::string& coordinator_ns)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  i.nh = nh;
  i.self = self;
  i.ns = absoluteNs(coordinator_ns);
  // Protocol timing is the responder's (its private params), so both ends agree.
  p::EndpointConfig cfg;
  cfg.self = self;
  cfg.responder = lastElement(i.ns);
  const std::string prm = i.ns + "/coordinator/";
  double reply_timeout = 0.2, backoff_max = 2.0;
  int window = 256, chunk_bytes = 256 * 1024, queue_bound = 20000;
  ros::param::param(prm + "reply_timeout", reply_timeout, reply_timeout);
  ros::param::param(prm + "backoff_max", backoff_max, backoff_max);
  ros::param::param(prm + "window", window, window);
  ros::param::param(prm + "chunk_bytes", chunk_bytes, chunk_bytes);
  ros::param::param(prm + "client_queue_bound", queue_bound, queue_bound);
  cfg.link.reply_timeout_ns = static_cast<int64_t>(reply_timeout * 1e9);
  cfg.link.backoff_max_ns = static_cast<int64_t>(backoff_max * 1e9);
  cfg.link.window = static_cast<size_t>(std::max(1, window));
  cfg.link.chunk_bytes = static_cast<size_t>(std::max(1024, chunk_bytes));
  cfg.queue_bound = static_cast<size_t>(std::max(1, queue_bound));
  i.endpoint = std::make_unique<p::Endpoint>(cfg, &i);
  i.endpoint->onDeliver([&i](const p::Message& m) { i.delivered.push_back(m); });
  i.endpoint->onFailed([&i](const std::string& d, uint64_t s, const std::string& r) {
    i.failures.push_back({d, s, r});
  });
  ros::CallbackQueueInterface* q = nh.getCallbackQueue();
  if (!q) q = ros::getGlobalCallbackQueue();
  i.flusher = std::make_unique<DeferredCall>(q, [&i] { i.flushNow(); });
  i.pub = nh.advertise<ProtocolPacket>(i.ns + "/inbox", 1000);
  i.sub = nh.subscribe(i.ns + "/outbox/" + self, 1000, &Impl::onPacket, &i,
                       ros::TransportHints().tcpNoDelay());
  i.status_sub = nh.subscribe(i.ns + "/team_status", 10, &Impl::onTeamStatus, &i);
  i.timer = nh.createSteadyTimer(ros::WallDuration(0.01), &Impl::onTimer, &i);
}

CoordinatorClient::~CoordinatorClient() {
  if (!impl_) return;
  impl_->timer.stop();
  impl_->sub.shutdown();
  impl_->status_sub.shutdown();
  impl_->flusher.reset();
}

const std::string& CoordinatorClient::self() const { return impl_->self; }

bool CoordinatorClient::sendPosition(const std::string& destination, protocol::PositionId id,
                                     const Position& position, std::string* error) {
  return impl_->sendMessage(destination, p::DataKind::POSITION, static_cast<uint8_t>(id), position,
                            error);
}

bool CoordinatorClient::sendEdgeMap(const std::string& destination, const EdgeMap& map,
                                    std::string* error) {
  return impl_->sendMessage(destination, p::DataKind::MAP, static_cast<uint8_t>(p::MapId::EDGE),
                            map, error);
}

bool CoordinatorClient::sendGrid(const std::string& destination,
                                 const nav_msgs::OccupancyGrid& grid, std::string* error) {
  return impl_->sendMessage(destination, p::DataKind::MAP,
                            static_cast<uint8_t>(p::MapId::OCCUPANCY_GRID), grid, error);
}

bool CoordinatorClient::sendFeatureMap(const std::string& destination, const FeatureMap& map,
                                       std::string* error) {
  return impl_->sendMessage(destination, p::DataKind::MAP, static_cast<uint8_t>(p::MapId::FEATURE),
                            map, error);
}

bool CoordinatorClient::sendScan(const std::string& destination, const ScanResult& scan,
                                 std::string* error) {
  return impl_->sendMessage(destination, p::DataKind::MAP,
                            static_cast<uint8_t>(p::MapId::RANGE_IMAGE), scan, error);
}

void CoordinatorClient::onPosition(PositionCallback cb) { impl_->on_position = std::move(cb); }
void CoordinatorClient::onEdgeMap(EdgeMapCallback cb) { impl_->on_edge = std::move(cb); }
void CoordinatorClient::onGrid(GridCallback cb) { impl_->on_grid = std::move(cb); }
void CoordinatorClient::onFeatureMap(FeatureMapCallback cb) { impl_->on_feature = std::move(cb); }
void CoordinatorClient::onScan(ScanCallback cb) { impl_->on_scan = std::move(cb); }
void CoordinatorClient::onTeamStatus(TeamStatusCallback cb) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->on_status = std::move(cb);
}
void CoordinatorClient::onDeliveryFailed(FailureCallback cb) { impl_->on_failed = std::move(cb); }

bool CoordinatorClient::isUp(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  if (!impl_->have_status) return false;
  for (const auto& r : impl_->status.robots) {
    if (r.robot == robot) return r.up;
  }
  return false;
}

}  // namespace coop_mapping
