// Client side of the responder protocol (thesis 5.2.2): how every master and slave sends and
// receives positions and maps. Nodes use this class, never the coordinator's raw topics.
//
// Payload types (the contract every node relies on):
//   positions (Table 5.2, ids 0..3)  -> coop_mapping::Position
//   map ID 0 edge map                -> coop_mapping::EdgeMap
//   map ID 1 occupancy grid          -> nav_msgs::OccupancyGrid
//   map ID 2 feature-based map       -> coop_mapping::FeatureMap
//   map ID 3 range image             -> coop_mapping::ScanResult (cloud + scanning pose)
// A master's command to a slave is a Position with id SLAVE_DESTINATION whose `tasks` hold the
// task list, followed by the FB map (id 2) and the OG map (id 1) (Fig. 5.3).
//
// Delivery is asynchronous, exactly once and in order per (source, destination); send*()
// returns false with *error only when the request is refused at once (unknown destination,
// invalid data, queue full). Failures detected later (destination declared down) are reported
// through onDeliveryFailed().
#pragma once

#include <geometry_msgs/Pose2D.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <functional>
#include <memory>
#include <string>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TeamStatus.h"
#include "coop_mapping/protocol/frame.h"

namespace coop_mapping {

class CoordinatorClient {
 public:
  using PositionCallback = std::function<void(const std::string& source, protocol::PositionId id,
                                              const Position& position)>;
  using EdgeMapCallback = std::function<void(const std::string& source, const EdgeMap&)>;
  using GridCallback =
      std::function<void(const std::string& source, const nav_msgs::OccupancyGrid&)>;
  using FeatureMapCallback = std::function<void(const std::string& source, const FeatureMap&)>;
  using ScanCallback = std::function<void(const std::string& source, const ScanResult&)>;
  using TeamStatusCallback = std::function<void(const TeamStatus&)>;
  using FailureCallback = std::function<void(const std::string& destination, uint64_t sequence,
                                             const std::string& reason)>;

  /// @brief Connects robot `self` (e.g. "master1") to its responder. `coordinator_ns` is the
  /// responder's namespace (param `coordinator_ns` of the robot's nodes, default "team1"), a
  /// responder name: always resolved in the global namespace.
  CoordinatorClient(ros::NodeHandle nh, const std::string& self, const std::string& coordinator_ns);
  ~CoordinatorClient();

  const std::string& self() const;

  /// @brief Sends a position (Fig. 5.4a/5.5a): VERIFY, REQ_POS_TX, STR_POS_TX, data, ACKNOWLEDGE.
  bool sendPosition(const std::string& destination, protocol::PositionId id,
                    const Position& position, std::string* error = nullptr);
  /// @brief Sends a map (Fig. 5.4b/5.5b): VERIFY, REQ_MAP_TX, STR_MAP_TX, data chunks,
  /// COMP_MAP_TX, ACKNOWLEDGE.
  bool sendEdgeMap(const std::string& destination, const EdgeMap& map,
                   std::string* error = nullptr);
  bool sendGrid(const std::string& destination, const nav_msgs::OccupancyGrid& grid,
                std::string* error = nullptr);
  bool sendFeatureMap(const std::string& destination, const FeatureMap& map,
                      std::string* error = nullptr);
  bool sendScan(const std::string& destination, const ScanResult& scan,
                std::string* error = nullptr);

  void onPosition(PositionCallback cb);
  void onEdgeMap(EdgeMapCallback cb);
  void onGrid(GridCallback cb);
  void onFeatureMap(FeatureMapCallback cb);
  void onScan(ScanCallback cb);
  /// @brief Liveness of the team (and the linked team), published by the responder.
  void onTeamStatus(TeamStatusCallback cb);
  void onDeliveryFailed(FailureCallback cb);

  /// @brief True while the responder's last TeamStatus says `robot` is up.
  bool isUp(const std::string& robot) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coop_mapping
