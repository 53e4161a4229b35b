// Conversions between ROS messages and the exploration library.
#include "coop_mapping/ros/exploration_conversions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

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

StrategyEvent toEventMsg(const ex::StrategyEvent& e) {
  StrategyEvent m;
  m.type = static_cast<uint8_t>(e.type);
  m.robot = e.robot;
  m.position.x = e.position.x;
  m.position.y = e.position.y;
  m.subarea = e.subarea;
  m.stamp = ros::Time(std::max(0.0, e.time));
  return m;
}

std::optional<ex::StrategyEvent> fromEventMsg(const StrategyEvent& m, std::string* error) {
  std::string why;
  if (m.type > StrategyEvent::ROBOT_DOWN)
    why = "unknown strategy event type " + std::to_string(m.type);
  else if (!std::isfinite(m.position.x) || !std::isfinite(m.position.y))
    why = "strategy event with a non-finite position";
  else if (m.subarea < -1)
    why = "strategy event with sub-area " + std::to_string(m.subarea);
  if (!why.empty()) {
    if (error) *error = why;
    return std::nullopt;
  }
  ex::StrategyEvent e;
  e.type = static_cast<ex::StrategyEventType>(m.type);
  e.robot = m.robot;
  e.position = ex::Point2D{m.position.x, m.position.y};
  e.subarea = m.subarea;
  e.time = m.stamp.toSec();
  return e;
}

Task toTaskMsg(const ex::ScanTask& s) {
  Task t;
  t.id = s.id;
  t.place.x = s.place.x;
  t.place.y = s.place.y;
  t.place.theta = s.place.theta;
  t.group = s.group;
  t.detection_time = ros::Time(std::max(0.0, s.detection_time));
  t.master = s.master;
  t.assigned_slave = s.assigned_slave;
  t.state = s.state;
  t.epoch = s.epoch;
  return t;
}

ex::ScanTask fromTaskMsg(const Task& t) {
  ex::ScanTask s;
  s.id = t.id;
  s.place = ex::Pose2D{t.place.x, t.place.y, t.place.theta};
  s.group = t.group;
  s.detection_time = t.detection_time.toSec();
  s.master = t.master;
  s.assigned_slave = t.assigned_slave;
  s.state = t.state;
  s.epoch = t.epoch;
  return s;
}

std::vector<ex::ScanTask> fromTaskMsgs(const std::vector<Task>& tasks) {
  std::vector<ex::ScanTask> out;
  out.reserve(tasks.size());
  for (const auto& t : tasks) out.push_back(fromTaskMsg(t));
  return out;
}

Position toAcknowledgementMsg(const ex::Acknowledgement& a, const std::string& frame) {
  Position p;
  p.header.stamp = ros::Time(std::max(0.0, a.stamp));
  p.header.frame_id = frame;
  p.pose.x = a.target.x;
  p.pose.y = a.target.y;
  for (const auto& e : a.events) p.events.push_back(toEventMsg(e));
  p.release = a.release;
  return p;
}

ex::Acknowledgement fromAcknowledgementMsg(const Position& p, std::vector<std::string>* dropped) {
  ex::Acknowledgement a;
  a.stamp = p.header.stamp.toSec();
  a.target = ex::Point2D{p.pose.x, p.pose.y};
  a.release = p.release;
  for (const auto& m : p.events) {
    std::string why;
    if (auto e = fromEventMsg(m, &why))
      a.events.push_back(*e);
    else if (dropped)
      dropped->push_back(why);
  }
  return a;
}

nav_msgs::Path toPathMsg(const std::vector<ex::Point2D>& path, const std::string& frame,
                         const ros::Time& stamp) {
  nav_msgs::Path p;
  p.header.stamp = stamp;
  p.header.frame_id = frame;
  for (const auto& q : path) {
    geometry_msgs::PoseStamped ps;
    ps.header = p.header;
    ps.pose.position.x = q.x;
    ps.pose.position.y = q.y;
    ps.pose.orientation.w = 1.0;
    p.poses.push_back(ps);
  }
  return p;
}

namespace {
visualization_msgs::Marker prospectText(const visualization_msgs::Marker& target,
                                        const ex::RegionEvaluation& e) {
  visualization_msgs::Marker txt = target;
  txt.ns = "prospects";
  txt.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  txt.pose.position.z = 0.5;
  txt.scale.z = 0.25;
  txt.color.r = txt.color.g = txt.color.b = 1.0;
  std::ostringstream os;
  os.precision(2);
  os << "Ed " << e.e_d << " El " << e.e_l << " cor " << e.e_cor << " E " << e.total
     << (e.allowed ? "" : " (x)");
  txt.text = os.str();
  return txt;
}
}  // namespace

visualization_msgs::MarkerArray toFrontierMarkers(const ex::PlanResult& r,
                                                  const ex::OccupancyGrid& grid,
                                                  const std::string& frame,
                                                  const ros::Time& stamp) {
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(clear);
  for (size_t i = 0; i < r.regions.size(); ++i) {
    const auto& reg = r.regions[i];
    const bool chosen = static_cast<int>(i) == r.region;
    visualization_msgs::Marker cells;
    cells.header.frame_id = frame;
    cells.header.stamp = stamp;
    cells.ns = "regions";
    cells.id = static_cast<int>(i);
    cells.type = visualization_msgs::Marker::POINTS;
    cells.scale.x = cells.scale.y = grid.resolution();
    cells.color.g = 1.0;
    cells.color.r = chosen ? 1.0 : 0.0;
    cells.color.a = 1.0;
    cells.pose.orientation.w = 1.0;
    for (const auto& c : reg.cells) {
      const auto w = grid.cellToWorld(c);
      geometry_msgs::Point p;
      p.x = w.x;
      p.y = w.y;
      cells.points.push_back(p);
    }
    arr.markers.push_back(cells);
    visualization_msgs::Marker t = cells;
    t.ns = "targets";
    t.type = visualization_msgs::Marker::SPHERE;
    t.points.clear();
    t.pose.position.x = reg.target_world.x;
    t.pose.position.y = reg.target_world.y;
    t.scale.x = t.scale.y = t.scale.z = 0.3;
    t.color.r = chosen ? 1.0 : 0.2;
    t.color.g = reg.reachable ? 0.2 : 0.6;
    t.color.b = 1.0;
    arr.markers.push_back(t);
    if (i < r.decision.evaluations.size())
      arr.markers.push_back(prospectText(t, r.decision.evaluations[i]));
  }
  return arr;
}

TaskList toTaskListMsg(const ex::TaskListOut& out, const std::string& master,
                       const std::string& strategy, const std::string& frame,
                       const ros::Time& stamp) {
  TaskList list;
  list.header.stamp = stamp;
  list.header.frame_id = frame;
  list.master = master;
  list.strategy = strategy;
  for (const auto& t : out.tasks) list.tasks.push_back(toTaskMsg(t));
  return list;
}

Position toCommandMsg(const ex::SlaveCommand& c, const ex::Point2D& master,
                      const std_msgs::Header& header) {
  Position cmd;
  cmd.header = header;
  cmd.pose.x = master.x;
  cmd.pose.y = master.y;
  for (const auto& t : c.tasks) cmd.tasks.push_back(toTaskMsg(t));
  return cmd;
}

Position toScanPlacesMsg(const ex::Pose2D& me, const std::vector<ex::ScanTask>& tasks,
                         const ros::Time& stamp) {
  Position p;
  p.header.stamp = stamp;
  p.pose.x = me.x;
  p.pose.y = me.y;
  p.pose.theta = me.theta;
  for (const auto& t : tasks) p.tasks.push_back(toTaskMsg(t));
  return p;
}

uint8_t toStatusState(ex::MasterState s) {
  switch (s) {
    case ex::MasterState::WAIT_INPUT:
      return RobotStatus::STATE_IDLE;
    case ex::MasterState::SWEEPING:
      return RobotStatus::STATE_SWEEPING;
    case ex::MasterState::PLANNING:
    case ex::MasterState::WAITING:
      return RobotStatus::STATE_PLANNING;
    case ex::MasterState::NAVIGATING:
      return RobotStatus::STATE_NAVIGATING;
    case ex::MasterState::DONE:
      return RobotStatus::STATE_DONE;
  }
  return RobotStatus::STATE_ERROR;
}

RobotStatus toMasterStatus(const ex::MasterExplorationLoop& loop, const std::string& robot,
                           const std::optional<ex::Pose2D>& pose, size_t open_cells,
                           size_t unknown_cells, const ex::Area& a) {
  RobotStatus s;
  s.robot = robot;
  s.role = RobotStatus::ROLE_MASTER;
  s.state = toStatusState(loop.state());
  if (pose) s.pose.x = pose->x, s.pose.y = pose->y, s.pose.theta = pose->theta;
  s.current_task = static_cast<uint32_t>(loop.step());
  const auto& grid = loop.grid();
  const double cell = grid.resolution() * grid.resolution();
  if (a.valid())
    s.explored_fraction =
        std::min(1.0, open_cells * cell / ((a.max_x - a.min_x) * (a.max_y - a.min_y)));
  else
    s.explored_fraction =
        static_cast<float>(open_cells) / std::max<size_t>(1, grid.size() - unknown_cells);
  s.tasks_total = static_cast<uint32_t>(loop.tasks().size());
  std::ostringstream os;
  os << ex::masterStateName(loop.state()) << "; " << loop.detail();
  if (loop.hasTarget()) os << "; target " << loop.target().x << " " << loop.target().y;
  s.detail = os.str();
  return s;
}

}  // namespace exploration_ros
}  // namespace coop_mapping
