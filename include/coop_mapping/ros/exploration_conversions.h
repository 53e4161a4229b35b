// Pure conversions between ROS messages and the ROS-free exploration library (no NodeHandle).
// The strategy events of 5.4 travel to the other master in the `events` of a Position with
// id MASTER_DESTINATION (the acknowledgement, StrategyEvent.msg); `release` says that the
// sender holds no target.
#pragma once

#include <geometry_msgs/Pose2D.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/LaserScan.h>
#include <visualization_msgs/MarkerArray.h>

#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/StrategyEvent.h"
#include "coop_mapping/Task.h"
#include "coop_mapping/TaskList.h"
#include "coop_mapping/exploration/master_exploration_loop.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/planner.h"
#include "coop_mapping/exploration/strategy.h"

namespace coop_mapping {
namespace exploration_ros {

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

/// @brief Strategy event <-> StrategyEvent message.
StrategyEvent toEventMsg(const exploration::StrategyEvent& e);
/// @brief nullopt (and *error) for an unknown type, a non-finite position or a sub-area < -1.
std::optional<exploration::StrategyEvent> fromEventMsg(const StrategyEvent& m,
                                                       std::string* error = nullptr);

/// @brief Scan task <-> Task message (the same fields).
Task toTaskMsg(const exploration::ScanTask& t);
exploration::ScanTask fromTaskMsg(const Task& t);
std::vector<exploration::ScanTask> fromTaskMsgs(const std::vector<Task>& tasks);

/// @brief Acknowledgement (position ID 1) -> Position: the target in `pose`, the strategy events
/// in `events`, `release` when the sender holds no target.
Position toAcknowledgementMsg(const exploration::Acknowledgement& a, const std::string& frame);
/// @brief Position ID 1 -> acknowledgement; malformed events are dropped, the reasons go to
/// *dropped (if given).
exploration::Acknowledgement fromAcknowledgementMsg(const Position& p,
                                                    std::vector<std::string>* dropped = nullptr);

/// @brief A master's task list (all its tasks) as the task_list topic carries it.
TaskList toTaskListMsg(const exploration::TaskListOut& out, const std::string& master,
                       const std::string& strategy, const std::string& frame,
                       const ros::Time& stamp);
/// @brief A slave's command packet position (ID 2): the master's position and the slave's list.
Position toCommandMsg(const exploration::SlaveCommand& c, const exploration::Point2D& master,
                      const std_msgs::Header& header);
/// @brief The ID 3 position with our planned scan places (master_scan_planning.h).
Position toScanPlacesMsg(const exploration::Pose2D& me,
                         const std::vector<exploration::ScanTask>& tasks, const ros::Time& stamp);
/// @brief RobotStatus state code of a master state (WAITING counts as planning).
uint8_t toStatusState(exploration::MasterState s);
/// @brief A master's RobotStatus: state, pose (when known), step, task count, detail, and the
/// explored fraction = open area over `area` (or over the known cells when `area` is invalid).
RobotStatus toMasterStatus(const exploration::MasterExplorationLoop& loop, const std::string& robot,
                           const std::optional<exploration::Pose2D>& pose, size_t open_cells,
                           size_t unknown_cells, const exploration::Area& area);

/// @brief The path of a plan as nav_msgs/Path.
nav_msgs::Path toPathMsg(const std::vector<exploration::Point2D>& path, const std::string& frame,
                         const ros::Time& stamp);
/// @brief rviz markers of a plan: the frontier regions (chosen one yellow), their targets and
/// their prospect values (eq. 4.2-4.7).
visualization_msgs::MarkerArray toFrontierMarkers(const exploration::PlanResult& r,
                                                  const exploration::OccupancyGrid& grid,
                                                  const std::string& frame, const ros::Time& stamp);

}  // namespace exploration_ros
}  // namespace coop_mapping
