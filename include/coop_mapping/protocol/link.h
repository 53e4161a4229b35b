// Reliable hops of the responder protocol (thesis 5.2.2, Figs. 5.4/5.5), ROS-free.
//
// A message travels source client -> responder [-> peer responder] -> destination client. Each
// hop runs the thesis' handshake per message: REQ_POS_TX -> STR_POS_TX -> DATA -> ACKNOWLEDGE
// for positions and REQ_MAP_TX -> STR_MAP_TX -> DATA chunks -> COMP_MAP_TX -> ACKNOWLEDGE for
// maps. Handshakes of different messages are pipelined (a window of them in flight) so the
// protocol is not bound by the round-trip time.
//
// Exactly-once, in-order delivery per stream (source, destination, session of the source):
// the source numbers its messages 1, 2, 3, ...; every hop receiver keeps the next expected
// sequence, suppresses duplicates (seq < next or already buffered: re-acknowledged, dropped)
// and releases messages strictly in sequence order. Every frame carries the hop sender's
// `base` = lowest sequence of that stream it may still send, so a receiver skips sequences
// that were refused or given up upstream and never waits for them.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "coop_mapping/protocol/frame.h"

namespace coop_mapping {
namespace protocol {

/// One stream: all messages of one source incarnation to one destination.
struct StreamKey {
  std::string source;
  std::string destination;
  uint64_t session = 0;
  bool operator<(const StreamKey& o) const {
    return std::tie(source, destination, session) < std::tie(o.source, o.destination, o.session);
  }
  bool operator==(const StreamKey& o) const {
    return source == o.source && destination == o.destination && session == o.session;
  }
};

/// One application message (a position or a whole map) with its Table 5.4 header.
struct Message {
  std::string source;
  std::string destination;
  uint64_t session = 0;
  uint64_t sequence = 0;
  DataKind kind = DataKind::POSITION;
  uint8_t id_type = 0;
  int64_t stamp_ns = 0;  ///< when the source sent it (steady clock, for latency)
  std::vector<uint8_t> payload;
  StreamKey key() const { return {source, destination, session}; }
};

/// Frames from one hop sender to one hop receiver (what a transport carries in one go).
struct Packet {
  std::string sender;
  std::vector<Frame> frames;
};

/// Abstract transport (ROS topics, the tests' fault injector, ...).
class Transport {
 public:
  virtual ~Transport() = default;
  /// @brief Hands a packet to hop `to`; may lose, duplicate, delay or reorder it.
  virtual void send(const std::string& to, Packet packet) = 0;
};

/// Timing and size knobs of a hop.
struct LinkConfig {
  int64_t reply_timeout_ns = 200'000'000;  ///< no STR/ACK within this: reschedule (5.2.2)
  int64_t backoff_max_ns = 2'000'000'000;  ///< cap of the exponential backoff
  size_t window = 256;                     ///< handshakes in flight per hop
  size_t chunk_bytes = 256 * 1024;         ///< map data chunk size (<= kMaxPayloadBytes)
  double bytes_per_s = 20e6;               ///< extends the ACK deadline of large maps
};

/// @brief The reply frame `d` (STR_*, ACKNOWLEDGE) for a frame of message stream/sequence.
Frame replyFrame(const Frame& to, Descriptor d);

/// Receiving side of every stream arriving at a node (client or responder).
class InboundStreams {
 public:
  explicit InboundStreams(size_t max_message_bytes = 64u << 20) : max_bytes_(max_message_bytes) {}
  /// @brief Handles REQ_*, DATA, COMP_MAP_TX: appends replies for the hop sender and the
  /// messages that became deliverable, in stream order, to *ready.
  void onFrame(const Frame& f, std::vector<Frame>* replies, std::vector<Message>* ready);
  /// @brief Next sequence this node will release for the stream (1 when unknown).
  uint64_t next(const StreamKey& key) const;
  uint64_t duplicates() const { return duplicates_; }
  size_t buffered() const;

 private:
  struct Partial {
    DataKind kind = DataKind::MAP;
    uint8_t id_type = 0;
    int64_t stamp_ns = 0;
    uint32_t count = 1;
    uint32_t have = 0;
    size_t bytes = 0;
    std::vector<std::vector<uint8_t>> chunks;
    std::vector<bool> got;
  };
  struct Stream {
    uint64_t next = 1;
    std::map<uint64_t, Message> complete;
    std::map<uint64_t, Partial> partial;
  };
  void release(Stream* s, std::vector<Message>* ready);
  void skipTo(Stream* s, uint64_t base, std::vector<Message>* ready);

  size_t max_bytes_;
  std::map<StreamKey, Stream> streams_;
  uint64_t duplicates_ = 0;
};

/// Sending side of one hop: the asynchronous FIFO of thesis 5.2.2 with rescheduling.
class OutboundHop {
 public:
  using BaseFn = std::function<uint64_t(const StreamKey&)>;
  enum class Reply { NONE, ACKED };

  OutboundHop(std::string hop, LinkConfig cfg, size_t bound);

  const std::string& hop() const { return hop_; }
  /// @brief Queues a message (newest request); false when the queue is full.
  bool push(Message m, int64_t now);
  /// @brief Messages held (queued or in flight).
  size_t depth() const { return index_.size(); }
  /// @brief Reschedules timed-out handshakes as the newest requests (with backoff) and starts
  /// new ones while the window allows; nothing is transmitted while the hop is down.
  void tick(int64_t now, bool hop_up, const BaseFn& base_of, std::vector<Frame>* out);
  /// @brief Handles STR_POS_TX / STR_MAP_TX (sends the data) and ACKNOWLEDGE (done: *done).
  Reply onReply(const Frame& f, int64_t now, const BaseFn& base_of, std::vector<Frame>* out,
                Message* done);
  /// @brief Notes that the hop sent us something: a request that timed out while the hop was
  /// talking was lost by chance and is retried without backoff.
  void heard(int64_t now) { last_heard_ = now; }
  /// @brief Removes and returns messages held longer than ttl (used while the hop is down).
  std::vector<Message> expire(int64_t now, int64_t ttl);
  /// @brief Removes and returns every held message.
  std::vector<Message> drain();
  /// @brief Lowest held sequence of a stream, or fallback when none is held.
  uint64_t minHeld(const StreamKey& key, uint64_t fallback) const;

  /// @brief Queues a reliable ERROR notice (retransmitted until ACKNOWLEDGE with kind NONE).
  void pushNotice(Frame notice, int64_t now);
  void ackNotice(const Frame& ack);
  size_t pendingNotices() const { return notices_.size(); }

  /// @brief One line per held message (state, attempts, deadlines) for diagnosis.
  std::string describe(int64_t now) const;

  uint64_t retried() const { return retried_; }
  uint64_t rescheduled() const { return rescheduled_; }
  uint64_t framesSent() const { return frames_sent_; }

 private:
  enum class State { QUEUED, REQUESTED, DATA_SENT };
  struct Entry {
    Message msg;
    State state = State::QUEUED;
    int attempts = 0;
    int64_t deadline = 0;
    int64_t not_before = 0;
    int64_t enqueued = 0;
    int64_t requested = 0;
    bool in_flight = false;
  };
  using List = std::list<Entry>;
  using Id = std::pair<StreamKey, uint64_t>;
  struct Notice {
    Frame frame;
    int64_t deadline = 0;
    int attempts = 0;
  };

  Frame header(const Entry& e, Descriptor d, const BaseFn& base_of) const;
  void request(List::iterator it, int64_t now, const BaseFn& base_of, std::vector<Frame>* out);
  void sendData(List::iterator it, int64_t now, const BaseFn& base_of, std::vector<Frame>* out);
  Message take(List::iterator it);  ///< removes an entry, returns its message
  int64_t backoff(int attempts) const;

  std::string hop_;
  LinkConfig cfg_;
  size_t bound_;
  List queued_;     ///< FIFO of waiting requests (front = oldest)
  List in_flight_;  ///< handshakes in progress, ordered by deadline
  std::map<Id, List::iterator> index_;
  std::map<StreamKey, std::set<uint64_t>> held_;
  std::map<Id, Notice> notices_;
  int64_t last_heard_ = INT64_MIN;
  uint64_t retried_ = 0;
  uint64_t rescheduled_ = 0;
  uint64_t frames_sent_ = 0;
};

}  // namespace protocol
}  // namespace coop_mapping
