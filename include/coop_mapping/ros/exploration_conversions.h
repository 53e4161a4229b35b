// Pure conversions between ROS messages and the ROS-free exploration library (no NodeHandle).
// The strategy events of 5.4 travel to the other master inside the `tasks` of a Position with
// id MASTER_DESTINATION (the acknowledgement): one Task per event with
//   group = kStrategyEventGroup + event type, id = sub-area + 1 (0 = none),
//   place = where it happened, master = the robot, detection_time = event time.
#pragma once

#include <geometry_msgs/Pose2D.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/LaserScan.h>

#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Task.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/strategy.h"

namespace coop_mapping {
namespace exploration_ros {

constexpr uint32_t kStrategyEventGroup = 0xFFFF0000u;

/// @brief sensor_msgs/LaserScan -> LaserScan2D; nullopt (and *error) for an inconsistent scan
/// (no beams, non-finite angles or increments, range_max <= 0). Ranges beyond `max_use_range`
/// (if > 0) become misses there (free up to max_use_range, no hit).
std::optional<exploration::LaserScan2D> fromLaserScan(const sensor_msgs::LaserScan& msg,
                                                      double max_use_range, std::string* error);

/// @brief Grid -> nav_msgs/OccupancyGrid (frame, stamp set by the caller).
void toGridMsg(const exploration::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg);
/// @brief nav_msgs/OccupancyGrid -> grid (identity orientation only); nullopt + *error otherwise.
std::optional<exploration::OccupancyGrid> fromGridMsg(const nav_msgs::OccupancyGrid& msg,
                                                      std::string* error);

/// @brief Edge map data <-> EdgeMap message (map ID 0).
EdgeMap toEdgeMapMsg(const exploration::EdgeMapData& data);
/// @brief nullopt + *error for non-finite points / pose.
std::optional<exploration::EdgeMapData> fromEdgeMapMsg(const EdgeMap& msg, std::string* error);

/// @brief FeatureMap (map frame) -> floor-plane landmarks for eq. 4.3 (non-finite skipped).
std::vector<exploration::Landmark2D> toLandmarks(const FeatureMap& map);

/// @brief Strategy event <-> Task (encoding in the file comment).
Task toTask(const exploration::StrategyEvent& e);
/// @brief nullopt when the task is not an encoded strategy event.
std::optional<exploration::StrategyEvent> fromTask(const Task& t);

}  // namespace exploration_ros
}  // namespace coop_mapping
