#include "coop_mapping/protocol/endpoint.h"

#include <algorithm>
#include <chrono>
#include <random>
#include <utility>

namespace coop_mapping {
namespace protocol {
namespace {
uint64_t randomSession() {
  std::random_device rd;
  const uint64_t t =
      static_cast<uint64_t>(std::chrono::high_resolution_clock::now().time_since_epoch().count());
  std::mt19937_64 g((static_cast<uint64_t>(rd()) << 32) ^ rd() ^ t);
  uint64_t s = 0;
  while (s == 0) s = g();
  return s;
}

bool plainName(const std::string& s) {
  if (s.empty() || s.size() > kMaxNameLength) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '/' || c == '-';
  });
}
}  // namespace

Endpoint::Endpoint(EndpointConfig cfg, Transport* transport)
    : cfg_(std::move(cfg)), transport_(transport), hop_(cfg_.responder, cfg_.link, SIZE_MAX) {
  if (cfg_.session == 0) cfg_.session = randomSession();
}

size_t Endpoint::pending() const {
  size_t n = hop_.depth();
  for (const auto& kv : dests_) n += kv.second.waiting.size();
  return n;
}

uint64_t Endpoint::baseOf(const StreamKey& k) const {
  uint64_t fallback = 1;
  auto it = dests_.find(k.destination);
  if (it != dests_.end()) {
    fallback =
        it->second.waiting.empty() ? it->second.next_seq : it->second.waiting.front().sequence;
  }
  return std::min(hop_.minHeld(k, fallback), fallback);
}

std::optional<uint64_t> Endpoint::send(const std::string& destination, DataKind kind,
                                       uint8_t id_type, std::vector<uint8_t> payload, int64_t now,
                                       std::string* error) {
  auto refuse = [&](const std::string& why) -> std::optional<uint64_t> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (!plainName(destination))
    return refuse("invalid destination address '" + destination.substr(0, 80) + "'");
  if (destination == cfg_.self) return refuse("destination is the sender itself");
  if (!isKnownIdType(kind, id_type) || kind == DataKind::NONE) {
    return refuse("unknown " + std::string(kind == DataKind::MAP ? "map" : "position") + " ID " +
                  std::to_string(id_type));
  }
  const size_t limit = kind == DataKind::POSITION
                           ? kMaxPayloadBytes
                           : static_cast<size_t>(kMaxChunks) * cfg_.link.chunk_bytes;
  if (payload.size() > limit) {
    return refuse("payload of " + std::to_string(payload.size()) + " bytes exceeds the limit of " +
                  std::to_string(limit));
  }
  if (pending() >= cfg_.queue_bound) {
    return refuse("local queue full (" + std::to_string(cfg_.queue_bound) + " messages)");
  }
  Dest& d = dests_[destination];
  Message m;
  m.source = cfg_.self;
  m.destination = destination;
  m.session = cfg_.session;
  m.sequence = d.next_seq++;
  m.kind = kind;
  m.id_type = id_type;
  m.stamp_ns = now;
  m.payload = std::move(payload);
  const uint64_t seq = m.sequence;
  if (d.state == Dest::State::VERIFIED) {
    hop_.push(std::move(m), now);
    hop_.tick(
        now, true, [this](const StreamKey& k) { return baseOf(k); }, &out_);
  } else {
    d.waiting.push_back(std::move(m));
    if (d.state == Dest::State::UNVERIFIED) {
      d.attempts = 0;
      sendVerify(destination, &d, now);
    }
  }
  return seq;
}

void Endpoint::sendVerify(const std::string& dst, Dest* d, int64_t now) {
  // Fig. 5.5: "The master first sends a message to test the availability of its destination."
  Frame v;
  v.descriptor = Descriptor::VERIFY;
  v.source = cfg_.self;
  v.destination = dst;
  out_.push_back(std::move(v));
  d->state = Dest::State::VERIFYING;
  ++d->attempts;
  int64_t wait = cfg_.link.reply_timeout_ns;
  for (int i = 1; i < d->attempts && wait < cfg_.link.backoff_max_ns; ++i) wait *= 2;
  d->verify_deadline = now + std::min(wait, cfg_.link.backoff_max_ns);
}

void Endpoint::fail(const std::string& dst, uint64_t seq, const std::string& reason) {
  if (!reported_.insert({dst, seq}).second) return;
  if (failed_) failed_(dst, seq, reason);
}

void Endpoint::failAll(const std::string& reason) {
  for (const Message& m : hop_.drain()) fail(m.destination, m.sequence, reason);
  for (auto& kv : dests_) {
    for (const Message& m : kv.second.waiting) fail(m.destination, m.sequence, reason);
    kv.second.waiting.clear();
    kv.second.state = Dest::State::UNVERIFIED;
  }
}

void Endpoint::onPacket(const Packet& packet, int64_t now) {
  if (packet.sender != cfg_.responder) return;  // only our responder talks to us
  last_heard_ = now;
  hop_.heard(now);
  const auto base = [this](const StreamKey& k) { return baseOf(k); };
  for (const Frame& f : packet.frames) {
    if (validate(f)) continue;
    switch (f.descriptor) {
      case Descriptor::VERIFY:
        if (f.destination == cfg_.self) {
          Frame r;
          r.descriptor = Descriptor::R_VERIFY;
          r.source = cfg_.self;
          r.destination = f.source;
          r.payload = {1};
          out_.push_back(std::move(r));
        }
        break;
      case Descriptor::R_VERIFY: {
        if (f.destination != cfg_.self) break;
        auto it = dests_.find(f.source);
        if (it == dests_.end() || it->second.state == Dest::State::VERIFIED) break;
        Dest& d = it->second;
        if (!f.error.empty()) {
          for (const Message& m : d.waiting) fail(m.destination, m.sequence, f.error);
          d.waiting.clear();
          d.state = Dest::State::UNVERIFIED;
          break;
        }
        // Known destination (up or down): the responder queues for it (5.2.2).
        d.state = Dest::State::VERIFIED;
        while (!d.waiting.empty()) {
          hop_.push(std::move(d.waiting.front()), now);
          d.waiting.pop_front();
        }
        break;
      }
      case Descriptor::REQ_POS_TX:
      case Descriptor::REQ_MAP_TX:
      case Descriptor::DATA:
      case Descriptor::COMP_MAP_TX: {
        if (f.destination != cfg_.self) break;
        std::vector<Message> ready;
        inbound_.onFrame(f, &out_, &ready);
        for (const Message& m : ready) {
          if (deliver_) deliver_(m);
        }
        break;
      }
      case Descriptor::STR_POS_TX:
      case Descriptor::STR_MAP_TX:
      case Descriptor::ACKNOWLEDGE:
        if (f.source == cfg_.self && f.kind != DataKind::NONE)
          hop_.onReply(f, now, base, &out_, nullptr);
        break;
      case Descriptor::ERROR:
        if (f.destination != cfg_.self) break;
        if (f.session == 0 || f.sequence == 0) {
          // Not about one message: we are not allowed to send at all (not a member).
          failAll(f.error);
          break;
        }
        out_.push_back(replyFrame(f, Descriptor::ACKNOWLEDGE));
        if (f.session == cfg_.session) {
          fail(f.source, f.sequence, f.error);
          auto it = dests_.find(f.source);
          if (it != dests_.end() && it->second.state == Dest::State::VERIFIED) {
            it->second.state = Dest::State::UNVERIFIED;  // verify again before the next message
            it->second.attempts = 0;
          }
        }
        break;
    }
  }
  hop_.tick(now, true, base, &out_);
}

void Endpoint::tick(int64_t now) {
  hop_.tick(
      now, true, [this](const StreamKey& k) { return baseOf(k); }, &out_);
  for (auto& [name, d] : dests_) {
    if (d.state == Dest::State::VERIFYING && now >= d.verify_deadline) sendVerify(name, &d, now);
  }
}

void Endpoint::flush() {
  if (out_.empty()) return;
  Packet p;
  p.sender = cfg_.self;
  p.frames.swap(out_);
  transport_->send(cfg_.responder, std::move(p));
}

}  // namespace protocol
}  // namespace coop_mapping
