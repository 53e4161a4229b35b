// ROS side of the responder protocol: ProtocolMessage/ProtocolPacket <-> protocol::Frame/Packet,
// ROS serialization of the typed payloads (the CoordinatorClient contract) and the payload
// validator the responder and the client apply (NaN poses, malformed grids and clouds, ...).
#pragma once

#include <geometry_msgs/Pose2D.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/callback_queue_interface.h>
#include <ros/serialization.h>

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/ProtocolMessage.h"
#include "coop_mapping/ProtocolPacket.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/protocol/edge_map.h"
#include "coop_mapping/protocol/link.h"

namespace coop_mapping {

/// @brief ProtocolMessage -> Frame (field by field; validate() is left to the caller).
protocol::Frame fromMsg(const ProtocolMessage& m);
/// @brief Frame -> ProtocolMessage.
ProtocolMessage toMsg(const protocol::Frame& f);
/// @brief Whole packets.
protocol::Packet fromMsg(const ProtocolPacket& p);
ProtocolPacket toMsg(const protocol::Packet& p);
/// @brief Moving variants (large map chunks are not copied).
protocol::Packet fromMsg(ProtocolPacket&& p);
ProtocolPacket toMsg(protocol::Packet&& p);

/// @brief nav_msgs/OccupancyGrid <-> protocol::GridMap (origin yaw is ignored: axis-aligned).
protocol::GridMap fromMsg(const nav_msgs::OccupancyGrid& g);
/// @brief coop_mapping/EdgeMap <-> protocol::EdgeMapData.
protocol::EdgeMapData fromMsg(const EdgeMap& e);
EdgeMap toMsg(const protocol::EdgeMapData& e, const std_msgs::Header& header);

/// @brief Edge map (thesis 5.2.1) of a grid seen from the scanning position, as a message.
EdgeMap makeEdgeMap(const nav_msgs::OccupancyGrid& grid, const geometry_msgs::Pose2D& scan_pose,
                    double sensor_range = 8.0);
/// @brief Reconstructs a received edge map into `grid` (ray casting from its scanning
/// position; cells outside the grid are ignored). @return cells written.
size_t fuseEdgeMap(const EdgeMap& edges, nav_msgs::OccupancyGrid* grid);

/// @brief ROS serialization of a message into a byte vector (the protocol payload).
template <typename T>
std::vector<uint8_t> serializePayload(const T& msg) {
  const uint32_t n = ros::serialization::serializationLength(msg);
  std::vector<uint8_t> out(n);
  ros::serialization::OStream s(out.data(), n);
  ros::serialization::serialize(s, msg);
  return out;
}

/// @brief Inverse of serializePayload(); false with *error on malformed bytes (never throws).
template <typename T>
bool deserializePayload(const std::vector<uint8_t>& bytes, T* msg, std::string* error) {
  try {
    // IStream takes a non-const pointer but only reads.
    ros::serialization::IStream s(const_cast<uint8_t*>(bytes.data()),
                                  static_cast<uint32_t>(bytes.size()));
    ros::serialization::deserialize(s, *msg);
    if (s.getLength() != 0) {
      if (error) *error = std::to_string(s.getLength()) + " trailing bytes after the message";
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    if (error) *error = std::string("malformed payload (") + e.what() + ")";
    return false;
  }
}

/// @brief Checks the payload of a message of the given kind and ID (Table 5.1/5.2 types of
/// the CoordinatorClient contract); returns the problem or nullopt.
std::optional<std::string> validatePayload(protocol::DataKind kind, uint8_t id_type,
                                           const std::vector<uint8_t>& payload);

/// @brief The semantic checks of validatePayload() on a typed message (the sender has it
/// already; no deserialization needed).
std::optional<std::string> checkMessage(const Position& m);
std::optional<std::string> checkMessage(const EdgeMap& m);
std::optional<std::string> checkMessage(const nav_msgs::OccupancyGrid& m);
std::optional<std::string> checkMessage(const FeatureMap& m);
std::optional<std::string> checkMessage(const ScanResult& m);

/// Runs a function once after the callbacks already queued (batches the frames produced by a
/// burst of callbacks into one packet per hop without adding a timer's delay).
class DeferredCall {
 public:
  DeferredCall(ros::CallbackQueueInterface* queue, std::function<void()> fn);
  ~DeferredCall();
  DeferredCall(const DeferredCall&) = delete;
  DeferredCall& operator=(const DeferredCall&) = delete;
  /// @brief Schedules the function unless it is already scheduled.
  void request();

 private:
  class Callback;
  ros::CallbackQueueInterface* queue_;
  std::function<void()> fn_;
  std::atomic<bool> pending_{false};
};

/// @brief Monotonic clock in ns shared by all processes of a host (protocol timeouts and
/// latency are network matters: wall time, not simulated time).
int64_t steadyNowNs();

}  // namespace coop_mapping
