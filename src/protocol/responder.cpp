#include "coop_mapping/protocol/responder.h"

#include <algorithm>
#include <sstream>
#include <utility>

namespace coop_mapping {
namespace protocol {
namespace {
constexpr size_t kLatencySamples = 4096;

std::string seconds(int64_t ns) {
  std::ostringstream o;
  o.precision(3);
  o << static_cast<double>(ns) * 1e-9 << " s";
  return o.str();
}
}  // namespace

std::vector<uint8_t> encodeMembers(const std::vector<std::pair<std::string, bool>>& members) {
  std::string s;
  for (const auto& m : members) s += m.first + ":" + (m.second ? "1" : "0") + "\n";
  return std::vector<uint8_t>(s.begin(), s.end());
}

std::vector<std::pair<std::string, bool>> decodeMembers(const std::vector<uint8_t>& payload) {
  std::vector<std::pair<std::string, bool>> out;
  std::string line;
  std::istringstream in(std::string(payload.begin(), payload.end()));
  while (std::getline(in, line)) {
    const auto c = line.rfind(':');
    if (c == std::string::npos || c == 0 || c + 2 != line.size()) continue;
    const char flag = line[c + 1];
    if (flag != '0' && flag != '1') continue;
    const std::string name = line.substr(0, c);
    if (name.size() > kMaxNameLength) continue;
    out.emplace_back(name, flag == '1');
  }
  return out;
}

Responder::Responder(ResponderConfig cfg, Transport* transport, PayloadValidator validator,
                     LogFn log)
    : cfg_(std::move(cfg)),
      transport_(transport),
      validator_(std::move(validator)),
      log_(std::move(log)),
      inbound_(cfg_.max_message_bytes) {
  for (const auto& r : cfg_.robots) members_[r] = Member{};
  for (const auto& r : cfg_.peer_robots) {
    if (!isMember(r)) peer_robots_[r] = false;
  }
  peer_ = Member{};
}

bool Responder::isPeerRobot(const std::string& n) const {
  return !cfg_.peer.empty() && peer_robots_.count(n) > 0;
}

bool Responder::hopUp(const std::string& hop) const {
  if (!cfg_.peer.empty() && hop == cfg_.peer) return peer_up_;
  auto it = members_.find(hop);
  return it != members_.end() && it->second.up;
}

OutboundHop& Responder::hopFor(const std::string& hop) {
  auto it = hops_.find(hop);
  if (it == hops_.end()) {
    it = hops_.emplace(hop, std::make_unique<OutboundHop>(hop, cfg_.link, cfg_.queue_bound)).first;
  }
  return *it->second;
}

std::string Responder::returnHop(const std::string& source) const {
  if (isMember(source)) return source;
  return cfg_.peer;
}

uint64_t Responder::baseOf(const StreamKey& k, const OutboundHop& h) const {
  return h.minHeld(k, inbound_.next(k));
}

void Responder::onPacket(const Packet& packet, int64_t now) {
  const std::string& from = packet.sender;
  const bool member = isMember(from);
  const bool peer = !cfg_.peer.empty() && from == cfg_.peer;
  if (!member && !peer) {
    // Only registered names may send (team membership from config).
    const std::string why =
        "'" + from.substr(0, kMaxNameLength) + "' is not a registered member of " + cfg_.name;
    m_.rejected += packet.frames.size();
    if (strangers_.insert(from).second) log(2, "refused frames: " + why);
    Frame e;
    e.descriptor = Descriptor::ERROR;
    e.source = cfg_.name;
    e.destination = from;
    e.error = why;
    if (!validate(e)) emit(from, std::move(e));
    return;
  }
  Member& mem = member ? members_[from] : peer_;
  mem.last_seen = now;
  if (auto h = hops_.find(from); h != hops_.end()) h->second->heard(now);
  if (member && !mem.up) {
    mem.up = true;
    status_changed_ = true;
    log(1, from + " is up");
  } else if (peer && !peer_up_) {
    peer_up_ = true;
    status_changed_ = true;
    log(1, "linked responder " + from + " is up");
  }
  for (const Frame& f : packet.frames) {
    if (auto why = validate(f)) {
      ++m_.rejected;
      log(2, "refused frame from " + from + ": " + *why);
      Frame e;
      e.descriptor = Descriptor::ERROR;
      e.source = cfg_.name;
      e.destination = from;
      e.error = why->substr(0, kMaxErrorLength);
      emit(from, std::move(e));
      continue;
    }
    if (member) {
      const bool reply = f.descriptor == Descriptor::STR_POS_TX ||
                         f.descriptor == Descriptor::STR_MAP_TX ||
                         f.descriptor == Descriptor::ACKNOWLEDGE;
      const std::string& claimed = reply ? f.destination : f.source;
      if (claimed != from) {
        ++m_.rejected;
        log(2, "refused " + descriptorName(static_cast<uint8_t>(f.descriptor)) + " from " + from +
                   ": it claims to be '" + claimed + "'");
        continue;
      }
    }
    handleFrame(f, from, now);
  }
  // Refill the windows the replies may have opened, at once (not at the next tick).
  for (auto& kv : hops_) {
    kv.second->tick(
        now, hopUp(kv.first), [&](const StreamKey& k) { return baseOf(k, *kv.second); },
        &out_[kv.first]);
  }
}

void Responder::handleFrame(const Frame& f, const std::string& from, int64_t now) {
  const bool from_peer = from == cfg_.peer;
  switch (f.descriptor) {
    case Descriptor::VERIFY: {
      Frame r;
      r.descriptor = Descriptor::R_VERIFY;
      r.destination = f.source;
      if (f.destination == cfg_.name) {
        r.source = cfg_.name;
        if (from_peer) {
          std::vector<std::pair<std::string, bool>> mine;
          for (const auto& kv : members_) mine.emplace_back(kv.first, kv.second.up);
          r.payload = encodeMembers(mine);
        } else {
          r.payload = {1};
        }
      } else if (from_peer) {
        return;  // the peer asks only about us
      } else {
        // Fig. 5.5: a client tests the availability of its destination.
        r.source = f.destination;
        if (isMember(f.destination)) {
          r.payload = {static_cast<uint8_t>(members_[f.destination].up ? 1 : 0)};
        } else if (isPeerRobot(f.destination)) {
          r.payload = {static_cast<uint8_t>(peer_up_ && peer_robots_[f.destination] ? 1 : 0)};
        } else if (!cfg_.peer.empty() && !peer_known_) {
          r.payload = {0};  // perhaps the linked responder's: it will decide
        } else {
          r.payload = {0};
          r.error = "unknown destination '" + f.destination + "' (not a member of " + cfg_.name +
                    (cfg_.peer.empty() ? "" : " or " + cfg_.peer) + ")";
        }
      }
      emit(from, std::move(r));
      return;
    }
    case Descriptor::R_VERIFY:
      if (from_peer) handlePeerStatus(f);
      return;  // a member's answer: last_seen is already updated
    case Descriptor::REQ_POS_TX:
    case Descriptor::REQ_MAP_TX:
    case Descriptor::DATA:
    case Descriptor::COMP_MAP_TX: {
      std::vector<Message> ready;
      inbound_.onFrame(f, &out_[from], &ready);
      for (auto& m : ready) process(std::move(m), from, now);
      return;
    }
    case Descriptor::STR_POS_TX:
    case Descriptor::STR_MAP_TX: {
      OutboundHop& h = hopFor(from);
      h.onReply(
          f, now, [&](const StreamKey& k) { return baseOf(k, h); }, &out_[from], nullptr);
      return;
    }
    case Descriptor::ACKNOWLEDGE: {
      OutboundHop& h = hopFor(from);
      if (f.kind == DataKind::NONE) {
        h.ackNotice(f);
        return;
      }
      Message done;
      if (h.onReply(
              f, now, [&](const StreamKey& k) { return baseOf(k, h); }, &out_[from], &done) ==
          OutboundHop::Reply::ACKED) {
        if (from_peer) {
          ++m_.forwarded;
        } else {
          ++m_.delivered;
          recordLatency(now - done.stamp_ns);
        }
      }
      return;
    }
    case Descriptor::ERROR:
      if (from_peer && f.session != 0 && f.sequence != 0) {
        // The linked responder refused or gave up a message we handed over: acknowledge and
        // pass the notice on to its source.
        emit(from, replyFrame(f, Descriptor::ACKNOWLEDGE));
        const std::string back = returnHop(f.destination);
        if (isMember(back)) notify(f, back, now);
      } else {
        log(2, "ERROR from " + from + ": " + f.error);
      }
      return;
  }
}

void Responder::handlePeerStatus(const Frame& f) {
  peer_known_ = true;
  for (const auto& [name, up] : decodeMembers(f.payload)) {
    if (isMember(name)) continue;
    auto it = peer_robots_.find(name);
    if (it == peer_robots_.end() || it->second != up) {
      peer_robots_[name] = up;
      status_changed_ = true;
    }
  }
}

void Responder::process(Message m, const std::string& from, int64_t now) {
  if (m.destination == m.source) return reject(m, "source and destination are the same", from, now);
  std::string hop;
  if (isMember(m.destination)) {
    hop = m.destination;
  } else if (from != cfg_.peer && !cfg_.peer.empty() &&
             (isPeerRobot(m.destination) || !peer_known_)) {
    // Until the linked responder has told us its members, unknown names go to it: it
    // refuses them itself if they are not its members either.
    hop = cfg_.peer;
  }
  if (hop.empty()) {
    return reject(m,
                  "unknown destination '" + m.destination + "' (not a member of " + cfg_.name +
                      (cfg_.peer.empty() ? "" : " or " + cfg_.peer) + ")",
                  from, now);
  }
  if (m.payload.size() > cfg_.max_message_bytes) {
    return reject(m,
                  "payload of " + std::to_string(m.payload.size()) +
                      " bytes exceeds the limit of " + std::to_string(cfg_.max_message_bytes),
                  from, now);
  }
  if (validator_) {
    if (auto why = validator_(m.kind, m.id_type, m.payload)) {
      return reject(m, "invalid " + idTypeName(m.kind, m.id_type) + ": " + *why, from, now);
    }
  }
  OutboundHop& h = hopFor(hop);
  if (h.depth() >= cfg_.queue_bound) {
    return reject(
        m, "queue for '" + hop + "' is full (" + std::to_string(cfg_.queue_bound) + " messages)",
        from, now);
  }
  h.push(std::move(m), now);
  ++m_.sent;
}

void Responder::reject(const Message& m, const std::string& reason, const std::string& hop,
                       int64_t now) {
  ++m_.rejected;
  log(2, "refused " + idTypeName(m.kind, m.id_type) + " #" + std::to_string(m.sequence) + " " +
             m.source + " -> " + m.destination + ": " + reason);
  Frame n;
  n.descriptor = Descriptor::ERROR;
  n.source = m.destination;
  n.destination = m.source;
  n.sequence = m.sequence;
  n.session = m.session;
  n.stamp_ns = m.stamp_ns;
  n.error = reason.substr(0, kMaxErrorLength);
  if (validate(n)) {  // unroutable names: nobody to tell
    return;
  }
  notify(n, hop, now);
}

void Responder::notify(const Frame& notice, const std::string& hop, int64_t now) {
  if (hop.empty()) return;
  hopFor(hop).pushNotice(notice, now);
}

void Responder::tick(int64_t now) {
  for (auto& [name, mem] : members_) {
    if (now - mem.last_verify >= cfg_.verify_period_ns) {
      Frame v;
      v.descriptor = Descriptor::VERIFY;
      v.source = cfg_.name;
      v.destination = name;
      emit(name, std::move(v));
      mem.last_verify = now;
    }
    const bool up = mem.last_seen != 0 && now - mem.last_seen < cfg_.down_timeout_ns;
    if (up != mem.up) {
      mem.up = up;
      status_changed_ = true;
      if (!up) log(2, name + " declared down (silent for " + seconds(now - mem.last_seen) + ")");
    }
  }
  if (!cfg_.peer.empty()) {
    if (now - peer_.last_verify >= cfg_.verify_period_ns) {
      Frame v;
      v.descriptor = Descriptor::VERIFY;
      v.source = cfg_.name;
      v.destination = cfg_.peer;
      emit(cfg_.peer, std::move(v));
      peer_.last_verify = now;
    }
    const bool up = peer_.last_seen != 0 && now - peer_.last_seen < cfg_.down_timeout_ns;
    if (up != peer_up_) {
      peer_up_ = up;
      status_changed_ = true;
      if (!up) {
        log(2, "linked responder " + cfg_.peer + " declared down (silent for " +
                   seconds(now - peer_.last_seen) + ")");
      }
    }
  }
  for (auto& kv : hops_) {
    const bool up = hopUp(kv.first);
    OutboundHop& h = *kv.second;
    h.tick(
        now, up, [&](const StreamKey& k) { return baseOf(k, h); }, &out_[kv.first]);
    if (up) continue;
    for (const Message& m : h.expire(now, cfg_.message_ttl_ns)) {
      ++m_.lost;
      const std::string why =
          "destination '" + m.destination + "' is down: gave up after " + seconds(now - m.stamp_ns);
      log(2, idTypeName(m.kind, m.id_type) + " #" + std::to_string(m.sequence) + " " + m.source +
                 " -> " + m.destination + " lost: " + why);
      Frame n;
      n.descriptor = Descriptor::ERROR;
      n.source = m.destination;
      n.destination = m.source;
      n.sequence = m.sequence;
      n.session = m.session;
      n.stamp_ns = m.stamp_ns;
      n.error = why;
      notify(n, returnHop(m.source), now);
    }
  }
}

void Responder::flush() {
  for (auto& kv : out_) {
    if (kv.second.empty()) continue;
    Packet p;
    p.sender = cfg_.name;
    p.frames.swap(kv.second);
    transport_->send(kv.first, std::move(p));
  }
}

std::string Responder::describeHop(const std::string& hop, int64_t now) const {
  auto it = hops_.find(hop);
  return it == hops_.end() ? std::string() : it->second->describe(now);
}

std::vector<RobotState> Responder::status() const {
  std::vector<RobotState> s;
  for (const auto& [name, mem] : members_) s.push_back({name, cfg_.name, mem.up, mem.last_seen});
  for (const auto& [name, up] : peer_robots_) {
    s.push_back({name, cfg_.peer, peer_up_ && up, peer_up_ ? peer_.last_seen : 0});
  }
  return s;
}

bool Responder::takeStatusChanged() {
  const bool c = status_changed_;
  status_changed_ = false;
  return c;
}

void Responder::recordLatency(int64_t ns) {
  const double ms = static_cast<double>(ns) * 1e-6;
  if (latency_ms_.size() < kLatencySamples) {
    latency_ms_.push_back(ms);
  } else {
    latency_ms_[latency_pos_] = ms;
    latency_pos_ = (latency_pos_ + 1) % kLatencySamples;
  }
}

ResponderMetrics Responder::metrics() const {
  ResponderMetrics m = m_;
  m.duplicates = inbound_.duplicates();
  for (const auto& kv : hops_) {
    m.retried += kv.second->retried();
    m.rescheduled += kv.second->rescheduled();
    m.queues.emplace_back(kv.first, kv.second->depth());
  }
  if (!latency_ms_.empty()) {
    std::vector<double> v = latency_ms_;
    auto at = [&](double q) {
      const size_t k =
          std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
      std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
      return v[k];
    };
    m.latency_p50_ms = at(0.5);
    m.latency_p99_ms = at(0.99);
  }
  return m;
}

ResponderHealth assessHealth(const ResponderMetrics& m, const std::vector<RobotState>& robots,
                             size_t queue_bound, bool has_peer, bool peer_up) {
  ResponderHealth h;
  std::vector<std::string> down, full, deep;
  size_t up = 0, deepest = 0;
  for (const auto& r : robots) {
    if (r.up)
      ++up;
    else
      down.push_back(r.name);
  }
  for (const auto& q : m.queues) {
    deepest = std::max(deepest, q.second);
    if (queue_bound > 0 && q.second >= queue_bound)
      full.push_back(q.first);
    else if (queue_bound > 0 && q.second * 5 >= queue_bound * 4)
      deep.push_back(q.first);
  }
  const auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
    return out;
  };
  std::vector<std::string> parts;
  if (!full.empty()) {
    h.level = 2;
    parts.push_back("queue full (messages refused) to " + join(full));
  }
  if (!down.empty()) parts.push_back("down: " + join(down));
  if (has_peer && !peer_up) parts.push_back("peer responder down");
  if (!deep.empty())
    parts.push_back("queue >= 80 % of " + std::to_string(queue_bound) + " to " + join(deep));
  if (m.lost > 0) parts.push_back(std::to_string(m.lost) + " messages lost (destination down)");
  if (parts.empty()) {
    h.message = std::to_string(up) + " robots up, deepest queue " + std::to_string(deepest);
    return h;
  }
  if (h.level == 0) h.level = 1;
  h.message = join(parts);
  return h;
}

}  // namespace protocol
}  // namespace coop_mapping
