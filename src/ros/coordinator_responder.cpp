#include "coop_mapping/ros/coordinator_responder.h"

#include <ros/callback_queue.h>

#include <sstream>

#include "coop_mapping/ProtocolMetrics.h"
#include "coop_mapping/TeamStatus.h"

namespace coop_mapping {
namespace p = protocol;

namespace {
int64_t ns(double s) { return static_cast<int64_t>(s * 1e9); }

/// A list of names from a YAML list, or from a string "a, b" / "[a, b]" (what rosrun's
/// _param:=value gives).
bool readNames(const ros::NodeHandle& pnh, const std::string& key, std::vector<std::string>* out) {
  if (pnh.getParam(key, *out)) return true;
  std::string s;
  if (!pnh.getParam(key, s)) return false;
  out->clear();
  std::string cur;
  for (char c : s + ",") {
    if (c == ',' || c == ' ' || c == '[' || c == ']' || c == '\'' || c == '"') {
      if (!cur.empty()) out->push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return true;
}

// The responder's log lines, prefixed with the coordinator's name, at their ROS level.
auto logTo(const std::string& name) {
  return [name](int level, const std::string& s) {
    switch (level) {
      case 0:
        ROS_DEBUG("coordinator %s: %s", name.c_str(), s.c_str());
        break;
      case 1:
        ROS_INFO("coordinator %s: %s", name.c_str(), s.c_str());
        break;
      case 2:
        ROS_WARN("coordinator %s: %s", name.c_str(), s.c_str());
        break;
      default:
        ROS_ERROR("coordinator %s: %s", name.c_str(), s.c_str());
        break;
    }
  };
}
}  // namespace

CoordinatorResponder::CoordinatorResponder(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  p::ResponderConfig cfg;
  const std::string own_ns = nh.getNamespace();
  pnh.param<std::string>("team", cfg.name, own_ns.substr(own_ns.rfind('/') + 1));
  if (cfg.name.empty()) cfg.name = "team1";
  if (!readNames(pnh, "robots", &cfg.robots) || cfg.robots.empty()) {
    ROS_FATAL(
        "coordinator %s: param ~robots (list of registered robot names) is missing or "
        "empty",
        cfg.name.c_str());
    return;
  }
  pnh.param<std::string>("peer_ns", peer_ns_, "");
  if (!peer_ns_.empty() && peer_ns_.front() != '/') peer_ns_ = "/" + peer_ns_;
  while (peer_ns_.size() > 1 && peer_ns_.back() == '/') peer_ns_.pop_back();
  cfg.peer = peer_ns_.empty() ? "" : peer_ns_.substr(peer_ns_.rfind('/') + 1);
  readNames(pnh, "peer_robots", &cfg.peer_robots);
  double verify_period = 0.5, down_timeout = 3.0, ttl = 30.0, reply_timeout = 0.2,
         backoff_max = 2.0, status_period = 0.5, metrics_period = 1.0, tick_period = 0.01;
  int queue_bound = 1000, window = 256, chunk_bytes = 256 * 1024, max_bytes = 32 << 20;
  pnh.param("verify_period", verify_period, verify_period);
  pnh.param("down_timeout", down_timeout, down_timeout);
  pnh.param("message_ttl", ttl, ttl);
  pnh.param("reply_timeout", reply_timeout, reply_timeout);
  pnh.param("backoff_max", backoff_max, backoff_max);
  pnh.param("queue_bound", queue_bound, queue_bound);
  pnh.param("window", window, window);
  pnh.param("chunk_bytes", chunk_bytes, chunk_bytes);
  pnh.param("max_message_bytes", max_bytes, max_bytes);
  pnh.param("status_period", status_period, status_period);
  pnh.param("metrics_period", metrics_period, metrics_period);
  pnh.param("tick_period", tick_period, tick_period);
  pnh.param("log_period", log_period_, log_period_);
  if (verify_period <= 0 || down_timeout <= verify_period || reply_timeout <= 0 ||
      queue_bound < 1 || window < 1 || chunk_bytes < 1024 ||
      chunk_bytes > static_cast<int>(p::kMaxPayloadBytes) || tick_period <= 0) {
    ROS_FATAL(
        "coordinator %s: inconsistent parameters (need verify_period > 0, down_timeout > "
        "verify_period, reply_timeout > 0, queue_bound >= 1, window >= 1, 1 KiB <= "
        "chunk_bytes <= 4 MiB, tick_period > 0)",
        cfg.name.c_str());
    return;
  }
  cfg.verify_period_ns = ns(verify_period);
  cfg.down_timeout_ns = ns(down_timeout);
  cfg.message_ttl_ns = ns(ttl);
  cfg.queue_bound = static_cast<size_t>(queue_bound);
  cfg.max_message_bytes = static_cast<size_t>(max_bytes);
  cfg.link.reply_timeout_ns = ns(reply_timeout);
  cfg.link.backoff_max_ns = ns(backoff_max);
  cfg.link.window = static_cast<size_t>(window);
  cfg.link.chunk_bytes = static_cast<size_t>(chunk_bytes);

  std::ostringstream robots;
  for (const auto& r : cfg.robots) robots << r << " ";
  ROS_INFO(
      "coordinator %s: robots [ %s], peer '%s', verify %.2f s, down after %.2f s, queue "
      "bound %d",
      cfg.name.c_str(), robots.str().c_str(), peer_ns_.c_str(), verify_period, down_timeout,
      queue_bound);
  responder_ = std::make_unique<p::Responder>(cfg, this, &validatePayload, logTo(cfg.name));

  ros::CallbackQueueInterface* q = nh.getCallbackQueue();
  if (!q) q = ros::getGlobalCallbackQueue();
  flusher_ = std::make_unique<DeferredCall>(q, [this] { responder_->flush(); });
  for (const auto& r : cfg.robots) publisherFor(r);
  if (!cfg.peer.empty()) publisherFor(cfg.peer);
  status_pub_ = nh.advertise<TeamStatus>("team_status", 10, /*latch=*/true);
  metrics_pub_ = nh.advertise<ProtocolMetrics>("metrics", 10);
  sub_ = nh.subscribe("inbox", 1000, &CoordinatorResponder::onPacket, this,
                      ros::TransportHints().tcpNoDelay());
  tick_timer_ =
      nh.createSteadyTimer(ros::WallDuration(tick_period), &CoordinatorResponder::onTick, this);
  status_timer_ = nh.createSteadyTimer(ros::WallDuration(status_period),
                                       &CoordinatorResponder::onStatusTimer, this);
  metrics_timer_ = nh.createSteadyTimer(ros::WallDuration(metrics_period),
                                        &CoordinatorResponder::onMetricsTimer, this);
  last_log_ = ros::WallTime::now();
  setupDiagnostics(nh, pnh, cfg.name);
  publishStatus();
}

// diagnostic_updater status of the coordinator (peers up, queues, lost).
void CoordinatorResponder::setupDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh,
                                            const std::string& name) {
  diag_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, pnh.getNamespace());
  diag_->setHardwareID(name);
  diag_->add("coordinator", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
    const p::ResponderMetrics m = responder_->metrics();
    const auto robots = responder_->status();
    const auto h = p::assessHealth(m, robots, responder_->config().queue_bound,
                                   !responder_->config().peer.empty(), responder_->peerUp());
    st.summary(static_cast<unsigned char>(h.level), h.message);
    size_t up = 0;
    for (const auto& r : robots) up += r.up ? 1 : 0;
    st.add("robots up", up);
    st.add("robots", robots.size());
    st.add("sent", m.sent);
    st.add("delivered", m.delivered);
    st.add("rejected", m.rejected);
    st.add("lost", m.lost);
    for (const auto& q : m.queues) st.add("queue " + q.first, q.second);
  });
}

CoordinatorResponder::~CoordinatorResponder() { flusher_.reset(); }

ros::Publisher& CoordinatorResponder::publisherFor(const std::string& hop) {
  auto it = pubs_.find(hop);
  if (it != pubs_.end()) return it->second;
  const bool peer = responder_ && hop == responder_->config().peer;
  const std::string topic = peer ? peer_ns_ + "/inbox" : "outbox/" + hop;
  return pubs_.emplace(hop, nh_.advertise<ProtocolPacket>(topic, 1000)).first->second;
}

void CoordinatorResponder::send(const std::string& to, p::Packet packet) {
  // Best-effort answers to unregistered senders go to their (unsubscribed) outbox too.
  publisherFor(to).publish(toMsg(std::move(packet)));
}

void CoordinatorResponder::onPacket(const boost::shared_ptr<ProtocolPacket>& msg) {
  responder_->onPacket(fromMsg(std::move(*msg)), steadyNowNs());
  if (responder_->takeStatusChanged()) publishStatus();
  flusher_->request();
}

void CoordinatorResponder::onTick(const ros::SteadyTimerEvent&) {
  responder_->tick(steadyNowNs());
  responder_->flush();
  if (responder_->takeStatusChanged()) publishStatus();
}

void CoordinatorResponder::onStatusTimer(const ros::SteadyTimerEvent&) {
  publishStatus();
  diag_->update();  // rate-limited by ~diagnostic_period (default 1 s)
}

void CoordinatorResponder::publishStatus() {
  TeamStatus s;
  s.header.stamp = ros::Time::now();
  s.coordinator = responder_->config().name;
  const int64_t now = steadyNowNs();
  for (const auto& r : responder_->status()) {
    RobotLiveness l;
    l.robot = r.name;
    l.up = r.up;
    if (r.last_seen_ns != 0) {
      const double age = static_cast<double>(now - r.last_seen_ns) * 1e-9;
      const double t = s.header.stamp.toSec() - age;
      if (t > 0) l.last_seen = ros::Time(t);
    }
    s.robots.push_back(l);
  }
  status_pub_.publish(s);
}

void CoordinatorResponder::onMetricsTimer(const ros::SteadyTimerEvent&) {
  const p::ResponderMetrics m = responder_->metrics();
  ProtocolMetrics out;
  out.header.stamp = ros::Time::now();
  out.sent = m.sent;
  out.delivered = m.delivered;
  out.retried = m.retried;
  out.rescheduled = m.rescheduled;
  out.rejected = m.rejected;
  out.lost = m.lost;
  for (const auto& q : m.queues) {
    out.queue_names.push_back(q.first);
    out.queue_depths.push_back(static_cast<uint32_t>(q.second));
  }
  out.latency_p50_ms = m.latency_p50_ms;
  out.latency_p99_ms = m.latency_p99_ms;
  metrics_pub_.publish(out);
  const ros::WallTime now = ros::WallTime::now();
  if ((now - last_log_).toSec() >= log_period_ && m.sent + m.rejected != logged_sent_) {
    last_log_ = now;
    logged_sent_ = m.sent + m.rejected;
    std::ostringstream q;
    for (const auto& d : m.queues) q << d.first << "=" << d.second << " ";
    ROS_INFO(
        "coordinator %s: sent %lu delivered %lu forwarded %lu retried %lu rescheduled %lu "
        "rejected %lu lost %lu duplicates %lu | queues %s| latency p50 %.3f ms p99 %.3f ms",
        responder_->config().name.c_str(), static_cast<unsigned long>(m.sent),
        static_cast<unsigned long>(m.delivered), static_cast<unsigned long>(m.forwarded),
        static_cast<unsigned long>(m.retried), static_cast<unsigned long>(m.rescheduled),
        static_cast<unsigned long>(m.rejected), static_cast<unsigned long>(m.lost),
        static_cast<unsigned long>(m.duplicates), q.str().c_str(), m.latency_p50_ms,
        m.latency_p99_ms);
  }
}

}  // namespace coop_mapping
