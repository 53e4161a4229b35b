// The parameters of master_explorer (doc/exploration.md): the ROS wiring's own (frames,
// coordinator, periods) and the exploration loop's (MasterLoopParams), read and checked once.
#pragma once

#include <ros/ros.h>

#include <string>

#include "coop_mapping/exploration/master_exploration_loop.h"

namespace coop_mapping {
namespace exploration_ros {

struct MasterExplorerConfig {
  std::string robot, map_frame, base_frame, odom_frame;
  std::string localization = "tf";  ///< tf | odom
  std::string coordinator_ns;
  bool use_coordinator = true;
  std::string slave_strategy = "distributed";
  double position_period = 2.0;
  double edge_map_period = 4.0;
  /// Grid publication (1 Hz sim) at most every grid_wall_period wall s: at 20-40x real time
  /// the 650 x 650 grid went out 20-40 times a wall second to the monitor and map fusion.
  double grid_wall_period = 0.5;
  exploration::MasterLoopParams loop;
};

/// @brief Reads every ~parameter; false after one ROS_ERROR line naming the bad one.
bool readMasterExplorerParams(ros::NodeHandle nh, ros::NodeHandle pnh, MasterExplorerConfig* cfg);

}  // namespace exploration_ros
}  // namespace coop_mapping
