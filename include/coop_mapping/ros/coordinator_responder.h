// The `coordinator` node (thesis 5.2.2 responder) as a thin ROS wrapper over
// protocol::Responder: one per master team, in namespace /team1 or /team2.
//
// Topics (relative to the node's namespace, e.g. /team1):
//   inbox            (coop_mapping/ProtocolPacket, in)  frames from the team's clients and the
//                                                       linked responder
//   outbox/<robot>   (coop_mapping/ProtocolPacket, out) frames for one registered robot
//   <peer_ns>/inbox  (out)                              frames for the linked responder
//   team_status      (coop_mapping/TeamStatus, latched) liveness of own and linked robots
//   metrics          (coop_mapping/ProtocolMetrics)     counters, queue depths, latency
//   /diagnostics     (diagnostic_msgs/DiagnosticArray)  "<team>: coordinator": robots up /
//                                                       down, queues, lost (assessHealth)
// Private params: see config/coordinator.yaml.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <memory>
#include <string>

#include "coop_mapping/ProtocolPacket.h"
#include "coop_mapping/protocol/responder.h"
#include "coop_mapping/ros/coordinator_conversions.h"

namespace coop_mapping {

class CoordinatorResponder : public protocol::Transport {
 public:
  /// @brief Reads params (private handle) and wires topics (public handle = team namespace).
  CoordinatorResponder(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~CoordinatorResponder() override;
  /// @brief False when the parameters are unusable (the node then shuts down).
  bool ok() const { return responder_ != nullptr; }

 private:
  void setupDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  void send(const std::string& to, protocol::Packet packet) override;
  void onPacket(const boost::shared_ptr<ProtocolPacket>& msg);
  void onTick(const ros::SteadyTimerEvent&);
  void onStatusTimer(const ros::SteadyTimerEvent&);
  void onMetricsTimer(const ros::SteadyTimerEvent&);
  void publishStatus();
  ros::Publisher& publisherFor(const std::string& hop);

  ros::NodeHandle nh_;
  std::string peer_ns_;
  std::unique_ptr<protocol::Responder> responder_;
  std::map<std::string, ros::Publisher> pubs_;
  ros::Subscriber sub_;
  ros::Publisher status_pub_;
  ros::Publisher metrics_pub_;
  ros::SteadyTimer tick_timer_, status_timer_, metrics_timer_;
  std::unique_ptr<DeferredCall> flusher_;
  std::unique_ptr<diagnostic_updater::Updater> diag_;
  double log_period_ = 10.0;
  ros::WallTime last_log_;
  uint64_t logged_sent_ = UINT64_MAX;
};

}  // namespace coop_mapping
