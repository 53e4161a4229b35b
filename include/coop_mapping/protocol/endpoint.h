// Client side of the responder protocol (thesis 5.2.2), ROS-free: what runs in every master
// and slave. Sending follows Fig. 5.5: VERIFY the destination (R_VERIFY from the responder;
// cached until the destination is reported down), then per message REQ_POS_TX -> STR_POS_TX ->
// DATA -> ACKNOWLEDGE (positions) or REQ_MAP_TX -> STR_MAP_TX -> DATA chunks -> COMP_MAP_TX ->
// ACKNOWLEDGE (maps). Receiving answers the responder's handshakes, suppresses duplicates and
// releases messages exactly once, in order per (source, destination). The responder's periodic
// VERIFY is answered with R_VERIFY.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/protocol/link.h"

namespace coop_mapping {
namespace protocol {

struct EndpointConfig {
  std::string self;                 ///< robot name ("master1")
  std::string responder = "team1";  ///< the team's responder address
  LinkConfig link;
  size_t queue_bound = 20000;  ///< messages held locally (not yet accepted by the responder)
  uint64_t session = 0;        ///< incarnation; 0: drawn at random
};

class Endpoint {
 public:
  using DeliverFn = std::function<void(const Message&)>;
  using FailFn = std::function<void(const std::string& destination, uint64_t sequence,
                                    const std::string& reason)>;

  Endpoint(EndpointConfig cfg, Transport* transport);

  /// @brief Queues a message; returns its sequence, or nullopt with *error when refused at once
  /// (invalid destination, too large, local queue full).
  std::optional<uint64_t> send(const std::string& destination, DataKind kind, uint8_t id_type,
                               std::vector<uint8_t> payload, int64_t now, std::string* error);
  void onPacket(const Packet& packet, int64_t now);
  void tick(int64_t now);
  void flush();

  void onDeliver(DeliverFn f) { deliver_ = std::move(f); }
  void onFailed(FailFn f) { failed_ = std::move(f); }

  const std::string& self() const { return cfg_.self; }
  uint64_t session() const { return cfg_.session; }
  /// @brief Messages not yet accepted by the responder.
  size_t pending() const;
  /// @brief Last time any frame from the responder arrived (0: never).
  int64_t lastHeard() const { return last_heard_; }
  uint64_t duplicates() const { return inbound_.duplicates(); }
  /// @brief Messages received (acknowledged) but waiting for an earlier one of their stream.
  size_t buffered() const { return inbound_.buffered(); }
  uint64_t retried() const { return hop_.retried(); }

 private:
  struct Dest {
    enum class State { UNVERIFIED, VERIFYING, VERIFIED } state = State::UNVERIFIED;
    uint64_t next_seq = 1;
    std::deque<Message> waiting;  ///< queued until R_VERIFY
    int64_t verify_deadline = 0;
    int attempts = 0;
  };
  uint64_t baseOf(const StreamKey& k) const;
  void sendVerify(const std::string& dst, Dest* d, int64_t now);
  void fail(const std::string& dst, uint64_t seq, const std::string& reason);
  void failAll(const std::string& reason);

  EndpointConfig cfg_;
  Transport* transport_;
  OutboundHop hop_;
  InboundStreams inbound_;
  std::map<std::string, Dest> dests_;
  std::set<std::pair<std::string, uint64_t>> reported_;  ///< failures already reported
  std::vector<Frame> out_;
  DeliverFn deliver_;
  FailFn failed_;
  int64_t last_heard_ = 0;
};

}  // namespace protocol
}  // namespace coop_mapping
