#include "coop_mapping/protocol/link.h"

#include <algorithm>
#include <utility>

namespace coop_mapping {
namespace protocol {

Frame replyFrame(const Frame& to, Descriptor d) {
  Frame r;
  r.descriptor = d;
  r.kind = to.kind;
  r.id_type = to.id_type;
  r.source = to.source;
  r.destination = to.destination;
  r.sequence = to.sequence;
  r.session = to.session;
  r.stamp_ns = to.stamp_ns;
  r.chunk_count = to.descriptor == Descriptor::COMP_MAP_TX ? to.chunk_count : 1;
  return r;
}

// ------------------------------------------------------------------------------------------
// InboundStreams
// ------------------------------------------------------------------------------------------

uint64_t InboundStreams::next(const StreamKey& key) const {
  auto it = streams_.find(key);
  return it == streams_.end() ? 1 : it->second.next;
}

size_t InboundStreams::buffered() const {
  size_t n = 0;
  for (const auto& kv : streams_) n += kv.second.complete.size() + kv.second.partial.size();
  return n;
}

void InboundStreams::release(Stream* s, std::vector<Message>* ready) {
  while (!s->complete.empty()) {
    auto it = s->complete.begin();
    if (it->first < s->next) {  // cannot happen (guarded on insert); keep the map clean
      s->complete.erase(it);
      continue;
    }
    if (it->first != s->next) break;
    ready->push_back(std::move(it->second));
    s->complete.erase(it);
    ++s->next;
  }
}

void InboundStreams::skipTo(Stream* s, uint64_t base, std::vector<Message>* ready) {
  // Everything below `base` that we hold is released in order; the gaps between will never
  // be sent again (refused or given up upstream).
  while (!s->complete.empty() && s->complete.begin()->first < base) {
    auto it = s->complete.begin();
    if (it->first >= s->next) ready->push_back(std::move(it->second));
    s->complete.erase(it);
  }
  s->partial.erase(s->partial.begin(), s->partial.lower_bound(base));
  s->next = std::max(s->next, base);
  release(s, ready);
}

void InboundStreams::onFrame(const Frame& f, std::vector<Frame>* replies,
                             std::vector<Message>* ready) {
  const StreamKey key{f.source, f.destination, f.session};
  auto [sit, fresh] = streams_.try_emplace(key);
  Stream& s = sit->second;
  if (fresh) {
    s.next = std::max<uint64_t>(f.base, 1);
  } else if (f.base > s.next) {
    skipTo(&s, f.base, ready);
  }
  const uint64_t seq = f.sequence;
  const bool done = seq < s.next || s.complete.count(seq) > 0;
  auto complete = [&](Message m) {
    s.complete.emplace(seq, std::move(m));
    replies->push_back(replyFrame(f, Descriptor::ACKNOWLEDGE));
    release(&s, ready);
  };
  switch (f.descriptor) {
    case Descriptor::REQ_POS_TX:
    case Descriptor::REQ_MAP_TX:
      if (done) {
        ++duplicates_;
        replies->push_back(replyFrame(f, Descriptor::ACKNOWLEDGE));
      } else {
        replies->push_back(replyFrame(f, f.descriptor == Descriptor::REQ_POS_TX
                                             ? Descriptor::STR_POS_TX
                                             : Descriptor::STR_MAP_TX));
      }
      return;
    case Descriptor::DATA: {
      if (done) {
        ++duplicates_;
        replies->push_back(replyFrame(f, Descriptor::ACKNOWLEDGE));
        return;
      }
      if (f.kind == DataKind::POSITION) {
        if (f.chunk_count != 1) return;  // positions are never chunked
        Message m{f.source, f.destination, f.session,  seq,
                  f.kind,   f.id_type,     f.stamp_ns, f.payload};
        complete(std::move(m));
        return;
      }
      Partial& p = s.partial[seq];
      if (p.chunks.size() != f.chunk_count || p.id_type != f.id_type) {
        p = Partial{};
        p.kind = f.kind;
        p.id_type = f.id_type;
        p.stamp_ns = f.stamp_ns;
        p.count = f.chunk_count;
        p.chunks.resize(f.chunk_count);
        p.got.assign(f.chunk_count, false);
      }
      if (!p.got[f.chunk_index]) {
        p.bytes += f.payload.size();
        if (p.bytes > max_bytes_) {  // a hostile sender cannot make us buffer without limit
          s.partial.erase(seq);
          return;
        }
        p.chunks[f.chunk_index] = f.payload;
        p.got[f.chunk_index] = true;
        ++p.have;
      }
      return;
    }
    case Descriptor::COMP_MAP_TX: {
      if (done) {
        ++duplicates_;
        replies->push_back(replyFrame(f, Descriptor::ACKNOWLEDGE));
        return;
      }
      auto pit = s.partial.find(seq);
      // Missing chunks: no ACKNOWLEDGE, the sender times out and sends the map again.
      if (pit == s.partial.end() || pit->second.have != pit->second.count ||
          pit->second.count != f.chunk_count) {
        return;
      }
      Partial& p = pit->second;
      Message m{f.source, f.destination, f.session, seq, p.kind, p.id_type, p.stamp_ns, {}};
      m.payload.reserve(p.bytes);
      for (auto& c : p.chunks) m.payload.insert(m.payload.end(), c.begin(), c.end());
      s.partial.erase(pit);
      complete(std::move(m));
      return;
    }
    default:
      return;
  }
}

// ------------------------------------------------------------------------------------------
// OutboundHop
// ------------------------------------------------------------------------------------------

OutboundHop::OutboundHop(std::string hop, LinkConfig cfg, size_t bound)
    : hop_(std::move(hop)), cfg_(cfg), bound_(bound) {
  cfg_.chunk_bytes = std::clamp<size_t>(cfg_.chunk_bytes, 1, kMaxPayloadBytes);
  cfg_.window = std::max<size_t>(cfg_.window, 1);
}

bool OutboundHop::push(Message m, int64_t now) {
  Id id{m.key(), m.sequence};
  if (index_.count(id)) return true;  // already held (duplicate hand-over)
  if (index_.size() >= bound_) return false;
  Entry e;
  e.enqueued = now;
  e.not_before = now;
  e.msg = std::move(m);
  held_[id.first].insert(id.second);
  queued_.push_back(std::move(e));
  index_.emplace(std::move(id), std::prev(queued_.end()));
  return true;
}

int64_t OutboundHop::backoff(int attempts) const {
  int64_t b = cfg_.reply_timeout_ns;
  for (int i = 1; i < attempts && b < cfg_.backoff_max_ns; ++i) b *= 2;
  return std::min(b, cfg_.backoff_max_ns);
}

Frame OutboundHop::header(const Entry& e, Descriptor d, const BaseFn& base_of) const {
  Frame f;
  f.descriptor = d;
  f.kind = e.msg.kind;
  f.id_type = e.msg.id_type;
  f.source = e.msg.source;
  f.destination = e.msg.destination;
  f.sequence = e.msg.sequence;
  f.session = e.msg.session;
  f.base = base_of(e.msg.key());
  f.stamp_ns = e.msg.stamp_ns;
  return f;
}

void OutboundHop::request(List::iterator it, int64_t now, const BaseFn& base_of,
                          std::vector<Frame>* out) {
  if (it->attempts > 0) ++retried_;
  it->state = State::REQUESTED;
  it->requested = now;
  it->deadline = now + cfg_.reply_timeout_ns;
  it->in_flight = true;
  out->push_back(header(
      *it, it->msg.kind == DataKind::POSITION ? Descriptor::REQ_POS_TX : Descriptor::REQ_MAP_TX,
      base_of));
  ++frames_sent_;
  in_flight_.splice(in_flight_.end(), queued_, it);
}

void OutboundHop::sendData(List::iterator it, int64_t now, const BaseFn& base_of,
                           std::vector<Frame>* out) {
  const auto& payload = it->msg.payload;
  if (it->msg.kind == DataKind::POSITION) {
    Frame f = header(*it, Descriptor::DATA, base_of);
    f.payload = payload;
    out->push_back(std::move(f));
    ++frames_sent_;
  } else {
    const size_t n =
        std::max<size_t>(1, (payload.size() + cfg_.chunk_bytes - 1) / cfg_.chunk_bytes);
    for (size_t i = 0; i < n; ++i) {
      Frame f = header(*it, Descriptor::DATA, base_of);
      f.chunk_index = static_cast<uint32_t>(i);
      f.chunk_count = static_cast<uint32_t>(n);
      const size_t lo = i * cfg_.chunk_bytes;
      const size_t hi = std::min(payload.size(), lo + cfg_.chunk_bytes);
      if (lo < hi) f.payload.assign(payload.begin() + lo, payload.begin() + hi);
      out->push_back(std::move(f));
    }
    Frame comp = header(*it, Descriptor::COMP_MAP_TX, base_of);
    comp.chunk_count = static_cast<uint32_t>(n);
    out->push_back(std::move(comp));
    frames_sent_ += n + 1;
  }
  it->state = State::DATA_SENT;
  it->deadline = now + cfg_.reply_timeout_ns +
                 static_cast<int64_t>(1e9 * static_cast<double>(payload.size()) / cfg_.bytes_per_s);
  in_flight_.splice(in_flight_.end(), in_flight_, it);
}

void OutboundHop::tick(int64_t now, bool hop_up, const BaseFn& base_of, std::vector<Frame>* out) {
  // 5.2.2: "If there is temporarily no reply from any one of the target destination, it
  // reschedules this request as the newest request it receives and continues with the other
  // request demands." We add an exponential backoff so a silent destination costs little; a
  // destination that kept talking lost the frame by chance and gets it again at once.
  for (auto it = in_flight_.begin(); it != in_flight_.end();) {
    auto cur = it++;
    if (cur->deadline > now) continue;
    cur->state = State::QUEUED;
    cur->in_flight = false;
    ++cur->attempts;
    cur->not_before = last_heard_ > cur->requested ? now : now + backoff(cur->attempts);
    queued_.splice(queued_.end(), in_flight_, cur);
    ++rescheduled_;
  }
  if (!hop_up) return;
  for (auto& kv : notices_) {
    Notice& n = kv.second;
    if (n.deadline > now) continue;
    out->push_back(n.frame);
    ++frames_sent_;
    ++n.attempts;
    n.deadline = now + backoff(n.attempts + 1);
  }
  size_t scanned = 0;
  for (auto it = queued_.begin();
       it != queued_.end() && in_flight_.size() < cfg_.window && scanned < 4 * cfg_.window;) {
    auto cur = it++;
    ++scanned;
    if (cur->not_before > now) continue;
    request(cur, now, base_of, out);
  }
}

OutboundHop::Reply OutboundHop::onReply(const Frame& f, int64_t now, const BaseFn& base_of,
                                        std::vector<Frame>* out, Message* done) {
  auto idx = index_.find(Id{StreamKey{f.source, f.destination, f.session}, f.sequence});
  if (idx == index_.end()) return Reply::NONE;  // late or duplicated reply
  auto it = idx->second;
  if (f.descriptor == Descriptor::STR_POS_TX || f.descriptor == Descriptor::STR_MAP_TX) {
    if (it->state == State::REQUESTED) sendData(it, now, base_of, out);
    return Reply::NONE;
  }
  if (f.descriptor == Descriptor::ACKNOWLEDGE) {
    Message m = take(it);
    if (done) *done = std::move(m);
    return Reply::ACKED;
  }
  return Reply::NONE;
}

Message OutboundHop::take(List::iterator it) {
  const StreamKey key = it->msg.key();
  const uint64_t seq = it->msg.sequence;
  Message m = std::move(it->msg);
  index_.erase(Id{key, seq});
  auto h = held_.find(key);
  if (h != held_.end()) {
    h->second.erase(seq);
    if (h->second.empty()) held_.erase(h);
  }
  if (it->in_flight) {
    in_flight_.erase(it);
  } else {
    queued_.erase(it);
  }
  return m;
}

std::vector<Message> OutboundHop::expire(int64_t now, int64_t ttl) {
  std::vector<Message> gone;
  for (List* l : {&in_flight_, &queued_}) {
    for (auto it = l->begin(); it != l->end();) {
      auto cur = it++;
      if (now - cur->enqueued <= ttl) continue;
      gone.push_back(take(cur));
    }
  }
  return gone;
}

std::vector<Message> OutboundHop::drain() { return expire(INT64_MAX, -1); }

uint64_t OutboundHop::minHeld(const StreamKey& key, uint64_t fallback) const {
  auto h = held_.find(key);
  return h == held_.end() || h->second.empty() ? fallback : *h->second.begin();
}

std::string OutboundHop::describe(int64_t now) const {
  std::string s;
  for (const List* l : {&in_flight_, &queued_}) {
    for (const Entry& e : *l) {
      s += e.msg.source + "->" + e.msg.destination + " #" + std::to_string(e.msg.sequence) +
           (e.state == State::QUEUED      ? " queued"
            : e.state == State::REQUESTED ? " requested"
                                          : " data-sent") +
           " attempts " + std::to_string(e.attempts) + " deadline " +
           std::to_string((e.deadline - now) / 1000000) + " ms, not before " +
           std::to_string((e.not_before - now) / 1000000) + " ms\n";
    }
  }
  return s;
}

void OutboundHop::pushNotice(Frame notice, int64_t now) {
  Id id{StreamKey{notice.source, notice.destination, notice.session}, notice.sequence};
  Notice n;
  n.frame = std::move(notice);
  n.deadline = now;  // sent at the next tick
  notices_[id] = std::move(n);
}

void OutboundHop::ackNotice(const Frame& ack) {
  notices_.erase(Id{StreamKey{ack.source, ack.destination, ack.session}, ack.sequence});
}

}  // namespace protocol
}  // namespace coop_mapping
