// Conversions between ROS messages and the exploration library.
#include "coop_mapping/ros/exploration_conversions.h"

#include <cmath>
#include <limits>

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;

std::optional<ex::LaserScan2D> fromLaserScan(const sensor_msgs::LaserScan& msg,
                                             double max_use_range, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<ex::LaserScan2D> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (msg.ranges.empty()) return fail("scan has no beams");
  if (!std::isfinite(msg.angle_min) || !std::isfinite(msg.angle_increment) ||
      msg.angle_increment == 0.0f)
    return fail("scan has a non-finite or zero angle increment");
  if (!(msg.range_max > 0.0f) || !std::isfinite(msg.range_max))
    return fail("scan range_max is not positive");
  ex::LaserScan2D s;
  s.angle_min = msg.angle_min;
  s.angle_increment = msg.angle_increment;
  s.range_min = std::isfinite(msg.range_min) ? std::max(0.0f, msg.range_min) : 0.0;
  const double use =
      max_use_range > 0.0 ? std::min<double>(max_use_range, msg.range_max) : msg.range_max;
  s.range_max = use;
  s.ranges.resize(msg.ranges.size());
  for (size_t i = 0; i < msg.ranges.size(); ++i) {
    const float r = msg.ranges[i];
    // >= the sensor's range_max means "no return"; beyond the range we use: free up to it
    s.ranges[i] = (std::isfinite(r) && (r >= msg.range_max || r >= use))
                      ? std::numeric_limits<float>::infinity()
                      : r;
  }
  return s;
}

void toGridMsg(const ex::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg) {
  msg->info.resolution = grid.resolution();
  msg->info.width = grid.width();
  msg->info.height = grid.height();
  msg->info.origin.position.x = grid.params().origin_x;
  msg->info.origin.position.y = grid.params().origin_y;
  msg->info.origin.position.z = 0.0;
  msg->info.origin.orientation.w = 1.0;
  const auto d = grid.toInt8();
  msg->data.assign(d.begin(), d.end());
}

std::optional<ex::OccupancyGrid> fromGridMsg(const nav_msgs::OccupancyGrid& msg,
                                             std::string* error) {
  const auto& q = msg.info.origin.orientation;
  if (msg.info.width == 0 || msg.info.height == 0 || !(msg.info.resolution > 0.0f) ||
      msg.data.size() != static_cast<size_t>(msg.info.width) * msg.info.height) {
    if (error) *error = "grid size / resolution / data length inconsistent";
    return std::nullopt;
  }
  if (std::fabs(q.x) > 1e-6 || std::fabs(q.y) > 1e-6 || std::fabs(q.z) > 1e-6) {
    if (error) *error = "rotated grid origins are not supported";
    return std::nullopt;
  }
  ex::GridParams p;
  p.width = msg.info.width;
  p.height = msg.info.height;
  p.resolution = msg.info.resolution;
  p.origin_x = msg.info.origin.position.x;
  p.origin_y = msg.info.origin.position.y;
  ex::OccupancyGrid g(p);
  g.fromInt8(std::vector<int8_t>(msg.data.begin(), msg.data.end()));
  return g;
}

EdgeMap toEdgeMapMsg(const ex::EdgeMapData& data) {
  EdgeMap m;
  m.scan_pose.x = data.scan_pose.x;
  m.scan_pose.y = data.scan_pose.y;
  m.scan_pose.theta = data.scan_pose.theta;
  m.sensor_range = data.sensor_range;
  m.obstacles.reserve(data.obstacles.size());
  for (const auto& p : data.obstacles) {
    geometry_msgs::Point32 q;
    q.x = p.x;
    q.y = p.y;
    m.obstacles.push_back(q);
  }
  for (const auto& p : data.free_ends) {
    geometry_msgs::Point32 q;
    q.x = p.x;
    q.y = p.y;
    m.free_ends.push_back(q);
  }
  return m;
}

std::optional<ex::EdgeMapData> fromEdgeMapMsg(const EdgeMap& msg, std::string* error) {
  ex::EdgeMapData d;
  d.scan_pose = ex::Pose2D{msg.scan_pose.x, msg.scan_pose.y, msg.scan_pose.theta};
  if (!std::isfinite(d.scan_pose.x) || !std::isfinite(d.scan_pose.y)) {
    if (error) *error = "edge map scan pose is not finite";
    return std::nullopt;
  }
  d.sensor_range = msg.sensor_range;
  for (const auto& p : msg.obstacles) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      if (error) *error = "edge map has a non-finite obstacle point";
      return std::nullopt;
    }
    d.obstacles.push_back(ex::Point2D{p.x, p.y});
  }
  for (const auto& p : msg.free_ends) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      if (error) *error = "edge map has a non-finite free end";
      return std::nullopt;
    }
    d.free_ends.push_back(ex::Point2D{p.x, p.y});
  }
  return d;
}

std::vector<ex::Landmark2D> toLandmarks(const FeatureMap& map) {
  std::vector<ex::Landmark2D> out;
  for (const auto& l : map.landmarks) {
    if (!std::isfinite(l.position.x) || !std::isfinite(l.position.y)) continue;
    out.push_back(ex::Landmark2D{l.position.x, l.position.y, 1.0});
  }
  return out;
}

Task toTask(const ex::StrategyEvent& e) {
  Task t;
  t.group = kStrategyEventGroup + static_cast<uint32_t>(e.type);
  t.id = e.subarea >= 0 ? static_cast<uint32_t>(e.subarea + 1) : 0u;
  t.place.x = e.position.x;
  t.place.y = e.position.y;
  t.master = e.robot;
  t.detection_time = ros::Time(std::max(0.0, e.time));
  t.state = Task::STATE_OPEN;
  return t;
}

std::optional<ex::StrategyEvent> fromTask(const Task& t) {
  if (t.group < kStrategyEventGroup || t.group > kStrategyEventGroup + 3u) return std::nullopt;
  if (!std::isfinite(t.place.x) || !std::isfinite(t.place.y)) return std::nullopt;
  ex::StrategyEvent e;
  e.type = static_cast<ex::StrategyEventType>(t.group - kStrategyEventGroup);
  e.subarea = t.id == 0 ? -1 : static_cast<int>(t.id) - 1;
  e.position = ex::Point2D{t.place.x, t.place.y};
  e.robot = t.master;
  e.time = t.detection_time.toSec();
  return e;
}

}  // namespace exploration_ros
}  // namespace coop_mapping
