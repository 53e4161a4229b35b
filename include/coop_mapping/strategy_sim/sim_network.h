// The communication of the strategy simulator (issue 11: "communication through the same
// protocol core (optionally with loss)"): the masters talk through the project's ROS-free
// responder protocol of thesis 5.2.2 (coop_protocol: one Responder per master team, linked
// team1 <-> team2, one Endpoint per master) over a simulated packet network with a fixed
// latency and seeded packet loss. Lost packets are retransmitted by the protocol (handshake
// timeouts, rescheduling), so loss delays messages instead of dropping them.
//
// What travels (the master approach of 4.3.2, Tables 5.1/5.2):
//   - POSITION ID 1 (destination of the master = the acknowledgement): the current target (or
//     "none held") plus the strategy events of 5.4 (sub-area reserved / finished, feature
//     extracted);
//   - POSITION ID 0 (actual position) at every stop;
//   - MAP ID 0 (edge map, 5.2.1) of every laser scan: obstacle edges + free ray ends + the
//     scanning position, reconstructed by the receiver with OccupancyGrid::insertEdgeMap().
// The payload codecs are ours (little-endian; the ROS node uses ROS messages for the same
// content); the frames, handshakes and reliability are the protocol core's.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/strategy.h"
#include "coop_mapping/protocol/endpoint.h"
#include "coop_mapping/protocol/responder.h"

namespace coop_mapping {
namespace strategy_sim {

struct NetworkConfig {
  double latency_s = 0.02;  ///< one-way delay of every packet (WLAN hop)
  double loss = 0.0;        ///< probability that a packet is lost (seeded)
  double tick_s = 0.05;     ///< protocol timer period (timeouts, VERIFY)
  uint32_t seed = 1;
};

struct NetworkStats {
  uint64_t messages_sent = 0;       ///< application messages handed to an endpoint
  uint64_t messages_delivered = 0;  ///< released to the destination robot
  uint64_t messages_failed = 0;     ///< reported failed by the protocol
  uint64_t packets = 0;             ///< packets handed to the network
  uint64_t packets_lost = 0;
  uint64_t payload_bytes = 0;   ///< application payload bytes sent
  double latency_mean_s = 0.0;  ///< send -> delivery of application messages
  double latency_max_s = 0.0;
};

/// Simulated network + protocol core for the masters of one run.
class SimNetwork {
 public:
  using DeliverFn =
      std::function<void(const std::string& to, const protocol::Message& m, double t)>;

  /// @brief One team per master ("team1" for robots[0], ...); responders linked pairwise.
  SimNetwork(const std::vector<std::string>& robots, const NetworkConfig& config);
  ~SimNetwork();

  /// @brief Queues an application message at sim time t; false with *error when refused.
  bool send(const std::string& from, const std::string& to, protocol::DataKind kind,
            uint8_t id_type, std::vector<uint8_t> payload, double t, std::string* error);
  /// @brief Runs the network (packets, protocol timers) up to sim time t.
  void advanceTo(double t);
  void onDeliver(DeliverFn f) { deliver_ = std::move(f); }
  /// @brief Application messages neither delivered nor failed yet.
  uint64_t inFlight() const {
    return stats_.messages_sent - stats_.messages_delivered - stats_.messages_failed;
  }
  const NetworkStats& stats() const { return stats_; }
  double now() const { return now_; }

 private:
  struct Port;
  struct Pending {
    double at;
    uint64_t order;
    std::string to;
    protocol::Packet packet;
    bool operator>(const Pending& o) const { return at != o.at ? at > o.at : order > o.order; }
  };
  void post(const std::string& to, protocol::Packet packet);
  void flushAll();
  int64_t ns(double t) const { return static_cast<int64_t>(t * 1e9); }

  NetworkConfig cfg_;
  std::mt19937 rng_;
  std::vector<std::unique_ptr<Port>> ports_;
  std::map<std::string, std::unique_ptr<protocol::Responder>> responders_;
  std::map<std::string, std::unique_ptr<protocol::Endpoint>> endpoints_;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> queue_;
  std::map<std::pair<std::string, uint64_t>, double> sent_at_;  ///< (source, sequence) -> t
  double now_ = 0.0;
  double next_tick_ = 0.0;
  uint64_t order_ = 0;
  double latency_sum_ = 0.0;
  NetworkStats stats_;
  DeliverFn deliver_;
};

/// The acknowledgement of 4.3.2 (POSITION ID 1) with the strategy events of 5.4.
struct Acknowledgement {
  bool has_target = false;
  exploration::Point2D target;
  std::vector<exploration::StrategyEvent> events;
};

std::vector<uint8_t> encodeAcknowledgement(const Acknowledgement& ack);
std::optional<Acknowledgement> decodeAcknowledgement(const std::vector<uint8_t>& bytes,
                                                     const std::string& robot);
std::vector<uint8_t> encodePose(const exploration::Pose2D& pose);
std::optional<exploration::Pose2D> decodePose(const std::vector<uint8_t>& bytes);
std::vector<uint8_t> encodeEdgeMap(const exploration::EdgeMapData& edges);
std::optional<exploration::EdgeMapData> decodeEdgeMap(const std::vector<uint8_t>& bytes);

}  // namespace strategy_sim
}  // namespace coop_mapping
