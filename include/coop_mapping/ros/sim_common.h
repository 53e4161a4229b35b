// ROS glue shared by the simulated drivers (odete_sim, rosi_sim): the world <-> map frame
// relation, URDF-based shapes of the other robots and their ground-truth poses.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/sim/robot_shape.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim_ros {

/// @brief "master" for names starting with "master", else "slave" (the other robots' shapes;
/// a robot's own type is its ~robot_type).
std::string robotTypeFromName(const std::string& name);
/// @brief Default URDF of a robot type: the package's config/urdf/odete2_<type>.urdf.
std::string defaultUrdfPath(const std::string& type);

/// The map frame is anchored at the start pose of one robot (master1 by default, thesis 5.1):
/// map = world transformed so that this start pose is the origin.
struct MapAnchor {
  sim::Pose2 origin;  ///< anchor pose in world coordinates
  /// @brief World pose -> map pose.
  sim::Pose2 toMap(const sim::Pose2& world) const;
  /// @brief Map pose -> world pose.
  sim::Pose2 toWorld(const sim::Pose2& map) const;
};

/// @brief Loads the world named by ~world (default "corridor_30x10") and the map anchor
/// (~map_anchor_robot, default "master1"). Logs one line and returns false on error.
bool loadWorld(ros::NodeHandle& pnh, std::shared_ptr<sim::World>* world, MapAnchor* anchor);

/// @brief geometry_msgs pose <-> Pose2 (yaw only).
geometry_msgs::Pose toPoseMsg(const sim::Pose2& p, double z = 0.0);
bool fromPoseMsg(const geometry_msgs::Pose& m, sim::Pose2* p);

/// Tracks the true poses of the other robots (their ground_truth/pose topics, in the map
/// frame) and turns them into world-frame primitives for the sensors.
class OtherRobots {
 public:
  /// @brief Reads ~other_robots (list of names), ~master_urdf, ~slave_urdf; subscribes to
  /// <parent namespace>/<name>/ground_truth/pose.
  bool init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const MapAnchor& anchor,
            const std::string& self);
  /// @brief World-frame primitives of every robot whose pose is known (robot_id = index).
  std::vector<sim::Primitive> primitives() const;
  /// @brief Collision discs (centre, radius) of the other robots.
  std::vector<std::pair<Eigen::Vector2d, double>> discs() const;
  const std::vector<std::string>& names() const { return names_; }
  /// @brief Latest world pose of a robot, if any arrived.
  bool pose(const std::string& name, sim::Pose2* p) const;

 private:
  void onPose(size_t index, const geometry_msgs::PoseStamped::ConstPtr& msg);
  MapAnchor anchor_;
  std::string node_name_;  ///< the owning node's private namespace, for log lines
  std::vector<std::string> names_;
  std::vector<const sim::RobotShape*> shapes_;
  std::map<std::string, sim::RobotShape> shape_by_type_;
  std::vector<ros::Subscriber> subs_;
  std::vector<bool> known_;
  std::vector<sim::Pose2> poses_;
  mutable std::mutex mutex_;
};

}  // namespace sim_ros
}  // namespace coop_mapping
