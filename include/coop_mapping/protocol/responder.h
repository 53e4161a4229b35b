// The responder of thesis 5.2.2 (ROS-free): one per master team. It receives transmission
// requests from the team's clients (the master and its slaves), keeps an asynchronous FIFO per
// destination, services them in order, reschedules a destination that does not reply as the
// newest request (with backoff), and watches liveness with periodic VERIFY (thesis 3.2:
// "detecting this malfunction is easily achieved ... if master A does not reply to any
// messages"). Two responders are linked (team1 <-> team2) so master-to-master traffic crosses.
//
// Every message is validated (Table 5.4 header, membership, payload via a pluggable validator,
// size, queue bound); a refused one is answered with an ERROR naming the problem, sent
// reliably back to its source. A message whose destination stays down longer than
// message_ttl is given up and reported to its source the same way; none is lost silently.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/protocol/link.h"

namespace coop_mapping {
namespace protocol {

/// @brief Checks a message payload; returns an error naming the problem, or nullopt.
using PayloadValidator = std::function<std::optional<std::string>(
    DataKind kind, uint8_t id_type, const std::vector<uint8_t>& payload)>;
/// Log sink: level 0 debug, 1 info, 2 warn, 3 error.
using LogFn = std::function<void(int level, const std::string& text)>;

struct ResponderConfig {
  std::string name = "team1";            ///< responder address ("team1")
  std::vector<std::string> robots;       ///< registered members (only they may send)
  std::string peer;                      ///< linked responder ("team2"), empty: none
  std::vector<std::string> peer_robots;  ///< peer's members known in advance (also learned)
  int64_t verify_period_ns = 500'000'000;
  int64_t down_timeout_ns = 3'000'000'000;
  int64_t message_ttl_ns = 30'000'000'000;  ///< give up a message whose destination is down
  size_t queue_bound = 1000;                ///< messages held per destination
  size_t max_message_bytes = 32u << 20;
  LinkConfig link;
};

struct RobotState {
  std::string name;
  std::string team;  ///< responder the robot belongs to
  bool up = false;
  int64_t last_seen_ns = 0;
};

struct ResponderMetrics {
  uint64_t sent = 0;         ///< messages accepted for delivery
  uint64_t delivered = 0;    ///< acknowledged by their destination robot
  uint64_t forwarded = 0;    ///< handed over to the linked responder
  uint64_t retried = 0;      ///< handshakes started again after a timeout
  uint64_t rescheduled = 0;  ///< timed-out requests moved to the back of the FIFO
  uint64_t rejected = 0;     ///< refused with ERROR
  uint64_t lost = 0;         ///< given up (destination down past message_ttl), reported
  uint64_t duplicates = 0;   ///< suppressed duplicate frames
  std::vector<std::pair<std::string, size_t>> queues;  ///< depth per destination hop
  double latency_p50_ms = 0.0;
  double latency_p99_ms = 0.0;
};

/// @brief A responder's health for /diagnostics (diagnostic_msgs levels 0 OK, 1 WARN, 2 ERROR).
struct ResponderHealth {
  int level = 0;
  std::string message;
};
/// @brief ERROR: a destination queue is full (new messages to it are refused). WARN: a robot
/// or the peer is down, a queue is >= 80 % of queue_bound, or messages were lost (given up
/// past message_ttl; reported to their senders). OK otherwise ("n robots up, deepest queue k").
ResponderHealth assessHealth(const ResponderMetrics& m, const std::vector<RobotState>& robots,
                             size_t queue_bound, bool has_peer, bool peer_up);

class Responder {
 public:
  Responder(ResponderConfig cfg, Transport* transport, PayloadValidator validator = {},
            LogFn log = {});

  /// @brief Handles a packet from hop `packet.sender` (a member, the peer, or a stranger).
  void onPacket(const Packet& packet, int64_t now);
  /// @brief Liveness (VERIFY), timeouts, rescheduling, window refill, give-ups.
  void tick(int64_t now);
  /// @brief Sends everything produced since the last flush, one packet per hop.
  void flush();

  /// @brief Own and peer robots with their liveness.
  std::vector<RobotState> status() const;
  /// @brief True once after any robot went up or down.
  bool takeStatusChanged();
  ResponderMetrics metrics() const;
  const ResponderConfig& config() const { return cfg_; }
  bool peerUp() const { return peer_up_; }
  /// @brief Held messages of one hop, for diagnosis.
  std::string describeHop(const std::string& hop, int64_t now) const;

 private:
  struct Member {
    int64_t last_seen = 0;
    int64_t last_verify = INT64_MIN / 2;
    bool up = false;
  };
  bool isMember(const std::string& n) const { return members_.count(n) > 0; }
  bool isPeerRobot(const std::string& n) const;
  bool hopUp(const std::string& hop) const;
  OutboundHop& hopFor(const std::string& hop);
  std::string returnHop(const std::string& source) const;
  void process(Message m, const std::string& from, int64_t now);
  void reject(const Message& m, const std::string& reason, const std::string& hop, int64_t now);
  void notify(const Frame& notice, const std::string& hop, int64_t now);
  void handleFrame(const Frame& f, const std::string& from, int64_t now);
  void handlePeerStatus(const Frame& f);
  void recordLatency(int64_t ns);
  void emit(const std::string& hop, Frame f) { out_[hop].push_back(std::move(f)); }
  void log(int level, const std::string& s) const {
    if (log_) log_(level, s);
  }
  uint64_t baseOf(const StreamKey& k, const OutboundHop& h) const;

  ResponderConfig cfg_;
  Transport* transport_;
  PayloadValidator validator_;
  LogFn log_;
  std::map<std::string, Member> members_;
  std::map<std::string, bool> peer_robots_;  ///< name -> up (as reported by the peer)
  Member peer_;
  bool peer_up_ = false;
  bool peer_known_ = false;  ///< the peer has sent its member list
  bool status_changed_ = true;
  std::map<std::string, std::unique_ptr<OutboundHop>> hops_;
  InboundStreams inbound_;
  std::map<std::string, std::vector<Frame>> out_;
  ResponderMetrics m_;
  std::set<std::string> strangers_;  ///< unregistered senders already warned about
  std::vector<double> latency_ms_;   ///< ring of recent samples
  size_t latency_pos_ = 0;
};

/// @brief Encodes the member list of an R_VERIFY sent to the peer ("name:1\n" per robot).
std::vector<uint8_t> encodeMembers(const std::vector<std::pair<std::string, bool>>& members);
/// @brief Decodes encodeMembers(); malformed lines are skipped.
std::vector<std::pair<std::string, bool>> decodeMembers(const std::vector<uint8_t>& payload);

}  // namespace protocol
}  // namespace coop_mapping
