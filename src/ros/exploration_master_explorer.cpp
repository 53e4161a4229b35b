// master_explorer node: general approach (Fig. 4.6) + master approach (Fig. 4.7 / 5.2).
#include "coop_mapping/ros/exploration_master_explorer.h"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>
#include <std_srvs/Trigger.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TaskList.h"
#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_mapping/ros/exploration_conversions.h"
#include "coop_mapping/ros/master_scan_planning.h"

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;
using protocol::PositionId;

namespace {
constexpr uint32_t kReleaseGroup = kStrategyEventGroup + 0xFFu;  // "I hold no target now"

std::string stripSlash(std::string s) {
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  return s;
}
const char* stateName(int s) {
  static const char* names[] = {"wait_input", "sweeping", "planning",
                                "navigating", "waiting",  "done"};
  return names[s];
}
}  // namespace

MasterExplorer::MasterExplorer(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  ok_ = readParameters();
  if (!ok_) return;
  scan_planning_ = std::make_unique<MasterScanPlanning>(pnh_, robot_);
  if (!(ok_ = scan_planning_->ok())) return;
  grid_ = std::make_unique<ex::OccupancyGrid>(grid_params_);
  std::string err;
  auto strategy = ex::makeStrategy(strategy_params_, &err);
  planner_ = std::make_unique<ex::ExplorationPlanner>(planner_params_, std::move(strategy));
  follower_ = ex::PathFollower(follower_params_);
  inflation_ = ex::inflationOffsets(*grid_, planner_params_.traversability);
  for (const auto& p : peers_) peer_state_[p].name = p;

  tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 5);
  grid_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("grid", 1, true);
  frontier_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("frontiers", 1, true);
  plan_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
  status_pub_ = nh_.advertise<RobotStatus>("status", 5, true);
  task_pub_ = nh_.advertise<TaskList>("task_list", 1, true);
  scan_results_pub_ = nh_.advertise<ScanResult>("scan_results", 10);
  scan_sub_ = nh_.subscribe("scan", 5, &MasterExplorer::onScan, this);
  odom_sub_ = nh_.subscribe("odom", 20, &MasterExplorer::onOdom, this);
  feature_sub_ = nh_.subscribe("feature_map", 2, &MasterExplorer::onFeatureMap, this);
  capture_client_ = nh_.serviceClient<std_srvs::Trigger>("stereo/capture");

  if (use_coordinator_) {
    client_ = std::make_unique<CoordinatorClient>(nh_, robot_, coordinator_ns_);
    client_->onPosition([this](const std::string& s, PositionId id, const Position& p) {
      onPeerPosition(s, id, p);
    });
    client_->onEdgeMap([this](const std::string& s, const EdgeMap& m) { onPeerEdgeMap(s, m); });
    client_->onTeamStatus([this](const TeamStatus& s) { onTeamStatus(s); });
    client_->onScan([this](const std::string& s, const ScanResult& r) {
      ROS_INFO("master_explorer %s: scan result of task %u from %s, republished", robot_.c_str(),
               r.task_id, s.c_str());
      scan_planning_->onScanResult(r);
      scan_results_pub_.publish(r);
    });
    client_->onDeliveryFailed([this](const std::string& d, uint64_t seq, const std::string& why) {
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: delivery %lu to %s failed: %s", robot_.c_str(),
                        static_cast<unsigned long>(seq), d.c_str(), why.c_str());
    });
  } else {
    ROS_INFO("master_explorer %s: use_coordinator false, exploring alone", robot_.c_str());
  }
  control_timer_ = nh_.createTimer(ros::Duration(0.1), &MasterExplorer::onControl, this);
  publish_timer_ = nh_.createTimer(ros::Duration(1.0), &MasterExplorer::onPublish, this);
  position_timer_ =
      nh_.createTimer(ros::Duration(position_period_), [this](const ros::TimerEvent&) {
        sendActualPosition();
        // refresh the acknowledgement so that the peer's reservation of our target does not expire
        if ((ros::Time::now() - last_ack_sent_).toSec() >= ack_refresh_) sendAcknowledgement({});
      });
  edge_timer_ = nh_.createTimer(ros::Duration(edge_map_period_), [this](const ros::TimerEvent&) {
    if (state_ != State::NAVIGATING ||
        (drive_edges_.obstacles.empty() && drive_edges_.free_ends.empty()))
      return;
    std::swap(sweep_edges_, drive_edges_);
    sendEdgeMap();
    std::swap(sweep_edges_, drive_edges_);
    drive_edges_ = ex::EdgeMapData{};
  });
  task_timer_ = nh_.createTimer(ros::Duration(5.0), [this](const ros::TimerEvent&) {
    planScanPlaces();
    sendTasksToSlaves();
  });
  ROS_INFO(
      "master_explorer %s: strategy %s, selection %s, grid %dx%d @ %.2f m, localization %s, peers "
      "%zu, slaves %zu",
      robot_.c_str(), strategy_params_.name.c_str(),
      ex::selectionMethodName(strategy_params_.prospect.method), grid_params_.width,
      grid_params_.height, grid_params_.resolution, localization_.c_str(), peers_.size(),
      slaves_.size());
}

MasterExplorer::~MasterExplorer() = default;

bool MasterExplorer::readParameters() {
  robot_ = stripSlash(pnh_.param<std::string>("robot", robotNameFromNamespace(nh_.getNamespace())));
  if (robot_.empty()) {
    ROS_ERROR("master_explorer: ~robot is empty and the node runs in the root namespace");
    return false;
  }
  map_frame_ = pnh_.param<std::string>("map_frame", "map");
  base_frame_ = pnh_.param<std::string>("base_frame", robot_ + "/base_link");
  odom_frame_ = pnh_.param<std::string>("odom_frame", robot_ + "/odom");
  localization_ = pnh_.param<std::string>("localization", "tf");
  if (localization_ != "tf" && localization_ != "odom") {
    ROS_ERROR("master_explorer: ~localization must be 'tf' or 'odom', got '%s'",
              localization_.c_str());
    return false;
  }
  std::vector<double> sp;
  if (pnh_.getParam("start_pose", sp)) {
    if (sp.size() != 3 || !std::isfinite(sp[0]) || !std::isfinite(sp[1]) || !std::isfinite(sp[2])) {
      ROS_ERROR("master_explorer: ~start_pose must be [x, y, theta] in the map frame");
      return false;
    }
    start_pose_ = ex::Pose2D{sp[0], sp[1], sp[2]};
  }
  pnh_.param("peers", peers_, std::vector<std::string>{});
  pnh_.param("slaves", slaves_, std::vector<std::string>{});
  peers_.erase(std::remove(peers_.begin(), peers_.end(), robot_), peers_.end());
  XmlRpc::XmlRpcValue ps;
  if (pnh_.getParam("peer_slaves", ps) && ps.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      if (it->second.getType() != XmlRpc::XmlRpcValue::TypeArray) continue;
      for (int i = 0; i < it->second.size(); ++i)
        if (it->second[i].getType() == XmlRpc::XmlRpcValue::TypeString)
          peer_slaves_[it->first].push_back(static_cast<std::string>(it->second[i]));
    }
  }
  coordinator_ns_ =
      pnh_.param<std::string>("coordinator_ns", "team1");  // a responder name (global)
  use_coordinator_ = pnh_.param("use_coordinator", true);

  // grid (4.2.1, Table 4.1)
  grid_params_.resolution = pnh_.param("resolution", 0.20);
  // The grid grows as the map grows (~grow, default): ~size_x / ~size_y are then only the first
  // extent around the origin; with ~grow false they are the fixed size.
  grid_grow_ = pnh_.param("grow", true);
  grid_growth_chunk_ = pnh_.param("growth_chunk", 20.0);
  grid_max_size_ = pnh_.param("max_size", 600.0);
  if (!(grid_growth_chunk_ > 0.0) || !(grid_max_size_ > 0.0)) {
    ROS_ERROR("master_explorer: ~growth_chunk and ~max_size must be positive (metres)");
    return false;
  }
  const double size_x = pnh_.param("size_x", 40.0), size_y = pnh_.param("size_y", 40.0);
  if (!(grid_params_.resolution > 0.0) || !(size_x > 0.0) || !(size_y > 0.0) ||
      size_x * size_y / (grid_params_.resolution * grid_params_.resolution) > 4.0e7) {
    ROS_ERROR(
        "master_explorer: ~resolution / ~size_x / ~size_y invalid (positive, at most 4e7 cells)");
    return false;
  }
  grid_params_.width = static_cast<int>(std::ceil(size_x / grid_params_.resolution));
  grid_params_.height = static_cast<int>(std::ceil(size_y / grid_params_.resolution));
  grid_params_.origin_x = pnh_.param("origin_x", -size_x / 2.0);
  grid_params_.origin_y = pnh_.param("origin_y", -size_y / 2.0);
  grid_params_.prior = pnh_.param("prior", 0.5);
  if (!(grid_params_.prior > 0.0 && grid_params_.prior < 1.0)) {
    ROS_ERROR("master_explorer: ~prior must be in (0, 1)");
    return false;
  }
  max_insert_range_ = pnh_.param("max_insert_range", 8.0);

  // planner
  planner_params_.traversability.robot_radius = pnh_.param("robot_radius", 0.40);
  planner_params_.traversability.comfort_clearance = pnh_.param("comfort_clearance", 0.8);
  planner_params_.traversability.clearance_cost = pnh_.param("clearance_cost", 3.0);
  if (!(planner_params_.traversability.robot_radius > 0.0) ||
      planner_params_.traversability.clearance_cost < 0.0) {
    ROS_ERROR("master_explorer: ~robot_radius must be positive and ~clearance_cost >= 0");
    return false;
  }
  planner_params_.frontier.robot_width = pnh_.param("robot_width", 0.80);
  planner_params_.blacklist_radius = pnh_.param("blacklist_radius", 0.6);
  planner_params_.max_failures = pnh_.param("max_failures", 2);

  // prospects (eq. 4.3-4.7) and strategy (5.4)
  auto& pp = strategy_params_.prospect;
  pp.a = pnh_.param("a", 1.0);
  pp.b = pnh_.param("b", 1.0);
  pp.l_min = pnh_.param("l_min", 0.0);
  pp.normalize_distance = pnh_.param("normalize_distance", true);
  pp.use_localizability = pnh_.param("use_localizability", true);
  pp.use_coordination = pnh_.param("use_coordination", true);
  pp.localizability.visibility_range = pnh_.param("visibility_range", 6.0);
  pp.localizability.no_feature_cost = pnh_.param("no_feature_cost", 10.0);
  pp.burgard_beta = pnh_.param("burgard_beta", 1.0);
  const std::string method = pnh_.param<std::string>("selection", "prospect");
  if (!ex::parseSelectionMethod(method, &pp.method)) {
    ROS_ERROR("master_explorer: ~selection must be prospect | nearest | burgard, got '%s'",
              method.c_str());
    return false;
  }
  coordination_range_ = pnh_.param("coordination_range", 4.0);
  strategy_params_.name = pnh_.param<std::string>("strategy", "frontier");
  strategy_params_.subareas = pnh_.param("subareas", 4);
  strategy_params_.t_task = pnh_.param("t_task", 10.0);
  std::vector<double> area;
  if (pnh_.getParam("area", area) && !area.empty()) {
    if (area.size() != 4 || !(area[2] > area[0]) || !(area[3] > area[1])) {
      ROS_ERROR("master_explorer: ~area must be [min_x, min_y, max_x, max_y] (map frame)");
      return false;
    }
    strategy_params_.area = ex::Area{area[0], area[1], area[2], area[3]};
  }
  std::string err;
  if (!ex::makeStrategy(strategy_params_, &err)) {
    ROS_ERROR("master_explorer: %s", err.c_str());
    return false;
  }

  // general approach
  sweep_speed_ = pnh_.param("sweep_speed", 0.8);
  sweep_angle_ = pnh_.param("sweep_angle", 2.0 * M_PI);
  stereo_captures_ = pnh_.param("stereo_captures", 4);
  nav_timeout_factor_ = pnh_.param("navigation_timeout_factor", 3.0);
  blocked_timeout_ = pnh_.param("blocked_timeout", 15.0);
  stuck_timeout_ = pnh_.param("stuck_timeout", 20.0);
  max_blocked_replans_ = std::max(1, pnh_.param("max_blocked_replans", 4));
  wait_period_ = pnh_.param("wait_period", 3.0);
  position_period_ = std::max(0.1, pnh_.param("position_period", 2.0));
  edge_map_period_ = std::max(0.2, pnh_.param("edge_map_period", 4.0));
  ack_refresh_ = std::max(1.0, pnh_.param("ack_refresh", 15.0));
  reservation_timeout_ = pnh_.param("reservation_timeout", 60.0);
  task_spacing_ = pnh_.param("task_spacing", 3.0);
  grid_wall_period_ = std::max(0.0, pnh_.param("grid_wall_period", 0.5));
  control_gap_ = pnh_.param("control_gap", 1.0);
  driver_max_step_ = pnh_.param("driver_max_step", 0.2);
  if (!(driver_max_step_ > 0.0)) {
    ROS_ERROR("master_explorer: ~driver_max_step must be positive");
    return false;
  }
  if (!(control_gap_ > 0.1)) {
    ROS_ERROR("master_explorer: ~control_gap must exceed the 0.1 s control period");
    return false;
  }
  trail_clear_radius_ = pnh_.param("trail_clear_radius", 0.45);
  blacklist_retries_ = std::max(0, pnh_.param("blacklist_retries", 2));
  early_arrival_radius_ = pnh_.param("early_arrival_radius", 0.6);
  slave_strategy_ = pnh_.param<std::string>("slave_strategy", "distributed");
  if (slave_strategy_ != "distributed" && slave_strategy_ != "centralized") {
    ROS_ERROR("master_explorer: ~slave_strategy must be distributed | centralized");
    return false;
  }
  follower_params_.max_linear = pnh_.param("max_linear", 0.3);
  follower_params_.max_angular = pnh_.param("max_angular", 1.0);
  follower_params_.lookahead = pnh_.param("lookahead", 0.6);
  follower_params_.goal_tolerance = pnh_.param("goal_tolerance", 0.3);
  follower_params_.obstacle_stop = pnh_.param("obstacle_stop", 0.55);
  follower_params_.front_half_width = pnh_.param("front_half_width", 0.40);
  follower_params_.robot_stop = pnh_.param("robot_stop", 1.0);
  speed_ = follower_params_.max_linear;
  if (!(sweep_speed_ > 0.0) || !(follower_params_.max_linear > 0.0) ||
      !(follower_params_.max_angular > 0.0)) {
    ROS_ERROR("master_explorer: ~sweep_speed, ~max_linear and ~max_angular must be positive");
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------- inputs
void MasterExplorer::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& p = msg->pose.pose;
  if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y) ||
      !std::isfinite(p.orientation.w)) {
    ROS_WARN_THROTTLE(5.0, "master_explorer %s: odometry with a non-finite pose ignored",
                      robot_.c_str());
    return;
  }
  odom_pose_ = ex::Pose2D{p.position.x, p.position.y, tf2::getYaw(p.orientation)};
  have_odom_ = true;
  // Driven time: the sim time the driver integrated motion over (it steps at most
  // driver_max_step per odometry message, odete_sim 0.2 s). A driver the loaded machine starves
  // steps rarely and its robot falls behind the clock; the stuck and navigation timeouts count
  // this time, not the clock's, so a slow driver is not a robot that is stuck.
  const ros::Time stamp = msg->header.stamp;
  if (!last_odom_stamp_.isZero() && stamp > last_odom_stamp_)
    driven_s_ += std::min((stamp - last_odom_stamp_).toSec(), driver_max_step_);
  if (last_odom_stamp_.isZero() || stamp > last_odom_stamp_) last_odom_stamp_ = stamp;
  last_odom_received_ = ros::Time::now();
}

bool MasterExplorer::currentPose(ex::Pose2D* pose) const {
  if (localization_ == "tf") {
    try {
      const auto t = tf_buffer_->lookupTransform(map_frame_, base_frame_, ros::Time(0));
      *pose = ex::Pose2D{t.transform.translation.x, t.transform.translation.y,
                         tf2::getYaw(t.transform.rotation)};
      return std::isfinite(pose->x) && std::isfinite(pose->y) && std::isfinite(pose->theta);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: no %s -> %s yet (%s)", robot_.c_str(),
                        map_frame_.c_str(), base_frame_.c_str(), e.what());
      return false;
    }
  }
  if (!have_odom_) return false;
  const double c = std::cos(start_pose_.theta), s = std::sin(start_pose_.theta);
  *pose = ex::Pose2D{start_pose_.x + c * odom_pose_.x - s * odom_pose_.y,
                     start_pose_.y + s * odom_pose_.x + c * odom_pose_.y,
                     ex::normalizeAngle(start_pose_.theta + odom_pose_.theta)};
  return true;
}

bool MasterExplorer::laserPose(const ros::Time& stamp, const std::string& frame,
                               ex::Pose2D* pose) const {
  geometry_msgs::TransformStamped t;
  try {
    if (localization_ == "tf") {
      try {
        t = tf_buffer_->lookupTransform(map_frame_, frame, stamp);
      } catch (const tf2::TransformException&) {
        t = tf_buffer_->lookupTransform(map_frame_, frame, ros::Time(0));
      }
      *pose = ex::Pose2D{t.transform.translation.x, t.transform.translation.y,
                         tf2::getYaw(t.transform.rotation)};
      return true;
    }
    t = tf_buffer_->lookupTransform(base_frame_, frame, ros::Time(0));  // static mount
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "master_explorer %s: no transform for the scan frame %s (%s)",
                      robot_.c_str(), frame.c_str(), e.what());
    return false;
  }
  ex::Pose2D base;
  if (!currentPose(&base)) return false;
  const double c = std::cos(base.theta), s = std::sin(base.theta);
  const double mx = t.transform.translation.x, my = t.transform.translation.y;
  *pose = ex::Pose2D{base.x + c * mx - s * my, base.y + s * mx + c * my,
                     ex::normalizeAngle(base.theta + tf2::getYaw(t.transform.rotation))};
  return true;
}

void MasterExplorer::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  // As octomap_server does with a tf MessageFilter: a scan is inserted only once the sensor
  // pose at its stamp is known (the pose of the 360 deg sweep changes by ~5 deg per 0.1 s).
  if (localization_ == "tf" &&
      !tf_buffer_->canTransform(map_frame_, msg->header.frame_id, msg->header.stamp)) {
    pending_scans_.push_back(msg);
    while (pending_scans_.size() > 20) pending_scans_.pop_front();
    return;
  }
  processScan(msg);
}

void MasterExplorer::processPendingScans() {
  const ros::Time now = ros::Time::now();
  while (!pending_scans_.empty()) {
    const auto& m = pending_scans_.front();
    if (tf_buffer_->canTransform(map_frame_, m->header.frame_id, m->header.stamp)) {
      processScan(m);
    } else if ((now - m->header.stamp).toSec() < 1.0) {
      break;  // wait for its transform
    } else {
      ROS_WARN_THROTTLE(10.0,
                        "master_explorer %s: no %s -> %s at a scan's stamp after 1 s: scan dropped",
                        robot_.c_str(), map_frame_.c_str(), m->header.frame_id.c_str());
    }
    pending_scans_.pop_front();
  }
}

void MasterExplorer::processScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::string err;
  const auto scan = fromLaserScan(*msg, max_insert_range_, &err);
  if (!scan) {
    ROS_WARN_THROTTLE(5.0, "master_explorer %s: scan rejected: %s", robot_.c_str(), err.c_str());
    return;
  }
  ex::Pose2D lp;
  if (!laserPose(msg->header.stamp, msg->header.frame_id, &lp)) return;
  ensureGridContains(ex::Point2D{lp.x - max_insert_range_, lp.y - max_insert_range_},
                     ex::Point2D{lp.x + max_insert_range_, lp.y + max_insert_range_});
  grid_->insertScan(lp, *scan);
  have_scan_ = true;
  // obstacles in the base frame for the follower's stop check
  ex::Pose2D base;
  if (currentPose(&base)) {
    grid_->clearDisc(ex::Point2D{base.x, base.y}, planner_params_.traversability.robot_radius);
    if (own_trail_.empty() || ex::distance(own_trail_.back(), ex::Point2D{base.x, base.y}) >= 0.3) {
      own_trail_.push_back(ex::Point2D{base.x, base.y});
      while (own_trail_.size() > 400) own_trail_.pop_front();  // the last ~120 m
    }
    obstacles_base_.clear();
    const double c = std::cos(base.theta), s = std::sin(base.theta);
    for (size_t i = 0; i < scan->ranges.size(); ++i) {
      const double r = scan->ranges[i];
      if (!std::isfinite(r) || r < scan->range_min) continue;
      const double a = lp.theta + scan->angle_min + i * scan->angle_increment;
      const double wx = lp.x + r * std::cos(a) - base.x, wy = lp.y + r * std::sin(a) - base.y;
      obstacles_base_.push_back(ex::Point2D{c * wx + s * wy, -s * wx + c * wy});
    }
  }
  // edge maps (map ID 0): the sweep's scans from the scanning position; while driving the
  // latest scan with its own pose
  if (state_ == State::SWEEPING) {
    sweep_edges_.scan_pose = lp;
    ex::appendScanToEdgeMap(lp, *scan, grid_->resolution(), &sweep_edges_);
  } else if (state_ == State::NAVIGATING) {
    drive_edges_ = ex::EdgeMapData{};
    drive_edges_.scan_pose = lp;
    ex::appendScanToEdgeMap(lp, *scan, grid_->resolution(), &drive_edges_);
  }
}

void MasterExplorer::onFeatureMap(const FeatureMap::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != map_frame_) {
    ROS_WARN_THROTTLE(10.0, "master_explorer %s: feature map in frame '%s', expected '%s': ignored",
                      robot_.c_str(), msg->header.frame_id.c_str(), map_frame_.c_str());
    return;
  }
  feature_map_ = *msg;
  landmarks_ = toLandmarks(*msg);
  if (!have_landmarks_)
    ROS_INFO("master_explorer %s: feature map received, E^l (eq. 4.3) in use", robot_.c_str());
  have_landmarks_ = true;
  // each newly extracted feature is an event of the dynamic strategy (5.4.3)
  std::vector<ex::StrategyEvent> events;
  for (size_t i = landmarks_seen_; i < landmarks_.size(); ++i)
    events.push_back(ex::StrategyEvent{ex::StrategyEventType::FEATURE_EXTRACTED, robot_,
                                       ex::Point2D{landmarks_[i].x, landmarks_[i].y}, -1,
                                       ros::Time::now().toSec()});
  landmarks_seen_ = std::max(landmarks_seen_, landmarks_.size());
  if (!events.empty()) {
    for (const auto& e : events) planner_->strategy().onEvent(e);
    sendAcknowledgement(events);
  }
}

// -------------------------------------------------------------------------------- master approach
void MasterExplorer::onPeerPosition(const std::string& source, PositionId id, const Position& p) {
  if (std::find(slaves_.begin(), slaves_.end(), source) != slaves_.end() ||
      std::any_of(peer_slaves_.begin(), peer_slaves_.end(), [&](const auto& kv) {
        return std::find(kv.second.begin(), kv.second.end(), source) != kv.second.end();
      })) {
    if (id == PositionId::ACTUAL && std::isfinite(p.pose.x) && std::isfinite(p.pose.y)) {
      slave_positions_[source] = ex::Point2D{p.pose.x, p.pose.y};
      clearRobotTrail(source, slave_positions_[source]);
    }
    // A slave's acknowledgement with a task FAILED: it gave the task up after its retries and
    // no live peer took it (slave_agent). Marked failed in our list: the task list tells the
    // slaves and the monitor that nobody will scan it (the run ends instead of waiting for it).
    if (id == PositionId::MASTER_DESTINATION) {
      for (const auto& t : p.tasks) {
        if (t.state != Task::STATE_FAILED || (!t.master.empty() && t.master != robot_)) continue;
        for (auto& mine : tasks_) {
          if (mine.id != t.id || mine.state == Task::STATE_FAILED) continue;
          mine.state = Task::STATE_FAILED;
          tasks_dirty_ = true;
          ROS_WARN(
              "master_explorer %s: %s reports task %u at (%.2f, %.2f) failed for good: not scanned",
              robot_.c_str(), source.c_str(), mine.id, mine.place.x, mine.place.y);
        }
      }
    }
    return;
  }
  auto it = peer_state_.find(source);
  if (it == peer_state_.end()) return;
  if (id ==
      PositionId::SCANNING) {  // the peer master's planned scan places (master_scan_planning.h)
    scan_planning_->onPeerTasks(source, p);
    return;
  }
  if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y)) {
    ROS_WARN("master_explorer %s: position from %s is not finite: ignored", robot_.c_str(),
             source.c_str());
    return;
  }
  Peer& peer = it->second;
  peer.up = true;
  if (id == PositionId::ACTUAL) {
    peer.pose = ex::Pose2D{p.pose.x, p.pose.y, p.pose.theta};
    peer.has_pose = true;
    peer.pose_stamp = ros::Time::now();
    planner_->strategy().updateMember(ex::TeamMember{source, peer.pose, speed_, true});
    clearRobotTrail(source, ex::Point2D{p.pose.x, p.pose.y});
    return;
  }
  if (id != PositionId::MASTER_DESTINATION) return;
  // The responder may re-order after a reschedule: only the newest acknowledgement counts.
  if (!peer.ack_stamp.isZero() && p.header.stamp < peer.ack_stamp) {
    ROS_INFO("master_explorer %s: stale acknowledgement from %s ignored", robot_.c_str(),
             source.c_str());
    return;
  }
  peer.ack_stamp = p.header.stamp;
  peer.ack_received = ros::Time::now();
  // Receive acknowledgement (Fig. 5.2 step 2a): the sender's next target; the E^cor exclusion
  // deletes it and every target in its sensor range from our list at the next evaluation.
  bool release = false;
  std::vector<ex::StrategyEvent> events;
  for (const auto& t : p.tasks) {
    if (t.group == kReleaseGroup) release = true;
    if (auto e = fromTask(t)) {
      e->robot = source;
      events.push_back(*e);
    }
  }
  applyEvents(events, source);
  if (release) {
    ROS_INFO("master_explorer %s: %s holds no target now", robot_.c_str(), source.c_str());
    peer.has_target = false;
    return;
  }
  peer.has_target = true;
  peer.target = ex::Point2D{p.pose.x, p.pose.y};
  ROS_INFO("master_explorer %s: %s acknowledged target (%.2f, %.2f)", robot_.c_str(),
           source.c_str(), p.pose.x, p.pose.y);
  // both chose neighbouring targets at the same time: the larger name yields and replans
  if (has_target_ && (state_ == State::NAVIGATING || state_ == State::PLANNING) &&
      robot_ > source && ex::distance(peer.target, target_) <= coordination_range_) {
    ROS_INFO("master_explorer %s: %s acknowledged a target %.1f m from ours: replanning",
             robot_.c_str(), source.c_str(), ex::distance(peer.target, target_));
    stop();
    has_target_ = false;
    setState(State::PLANNING, "target taken by " + source);
  }
}

void MasterExplorer::applyEvents(const std::vector<ex::StrategyEvent>& events,
                                 const std::string& source) {
  for (const auto& e : events) planner_->strategy().onEvent(e);
  if (!events.empty())
    ROS_DEBUG("master_explorer %s: %zu strategy events from %s", robot_.c_str(), events.size(),
              source.c_str());
}

void MasterExplorer::onPeerEdgeMap(const std::string& source, const EdgeMap& m) {
  if (!peer_state_.count(source)) return;
  std::string err;
  const auto d = fromEdgeMapMsg(m, &err);
  if (!d) {
    ROS_WARN("master_explorer %s: edge map from %s rejected: %s", robot_.c_str(), source.c_str(),
             err.c_str());
    return;
  }
  // Receive edge map + scanning position: reconstruct by ray casting and fuse (5.2.1).
  ex::Point2D lo{d->scan_pose.x, d->scan_pose.y}, hi = lo;
  for (const auto* pts : {&d->obstacles, &d->free_ends})
    for (const auto& q : *pts) {
      if (!std::isfinite(q.x) || !std::isfinite(q.y)) continue;
      lo = ex::Point2D{std::min(lo.x, q.x), std::min(lo.y, q.y)};
      hi = ex::Point2D{std::max(hi.x, q.x), std::max(hi.y, q.y)};
    }
  ensureGridContains(lo, hi);
  grid_->insertEdgeMap(ex::Point2D{d->scan_pose.x, d->scan_pose.y}, d->obstacles, d->free_ends);
  // The peer's laser saw our body where it stood: that floor is free (its range + our radius).
  clearOwnTrail(ex::Point2D{d->scan_pose.x, d->scan_pose.y},
                (std::isfinite(d->sensor_range) ? std::min(d->sensor_range, 30.0) : 8.0) + 1.0);
}

void MasterExplorer::ensureGridContains(const ex::Point2D& lo, const ex::Point2D& hi) {
  if (!grid_grow_) return;
  const double margin =
      1.0;  // a cell ring of unknown around everything seen keeps frontiers closed
  const auto g = grid_->growToContain(ex::Point2D{lo.x - margin, lo.y - margin},
                                      ex::Point2D{hi.x + margin, hi.y + margin}, grid_growth_chunk_,
                                      grid_max_size_);
  if (g.grew) {
    const auto& p = grid_->params();
    ROS_INFO("master_explorer %s: grid grown to %.0f x %.0f m (origin %.1f, %.1f)", robot_.c_str(),
             p.width * p.resolution, p.height * p.resolution, p.origin_x, p.origin_y);
  }
  if (g.clipped && !grid_clipped_warned_) {
    grid_clipped_warned_ = true;
    ROS_WARN(
        "master_explorer %s: the map reaches ~max_size (%.0f m per side): the grid stops growing "
        "there",
        robot_.c_str(), grid_max_size_);
  }
}

void MasterExplorer::clearRobotTrail(const std::string& robot, const ex::Point2D& p) {
  if (!(trail_clear_radius_ > 0.0)) return;
  auto it = last_reported_.find(robot);
  if (it == last_reported_.end()) {
    last_reported_[robot] = p;
    return;
  }
  // The way from the trail's start to the reported position, but not the robot's body there
  // now (keep radius: body 0.40 m + a cell); a robot standing still clears nothing. A jump of
  // more than 5 m between two reports (a lost position, a restart) is no trail.
  const double d = ex::distance(it->second, p);
  if (d >= 5.0) {
    it->second = p;
    return;
  }
  grid_->clearTrail(it->second, p, trail_clear_radius_, trail_clear_radius_ + 0.35);
  // The trail starts anew once the robot is clear of its start (its cells there are cleared).
  if (d >= 2.0 * trail_clear_radius_ + 0.35) it->second = p;
}

void MasterExplorer::clearOwnTrail(const ex::Point2D& near, double range) {
  if (!(trail_clear_radius_ > 0.0)) return;
  for (size_t i = 1; i < own_trail_.size(); ++i)
    if (ex::distance(own_trail_[i], near) <= range)
      grid_->clearTrail(own_trail_[i - 1], own_trail_[i], trail_clear_radius_);
}

void MasterExplorer::onTeamStatus(const TeamStatus& s) {
  for (const auto& r : s.robots) {
    auto it = peer_state_.find(r.robot);
    if (it == peer_state_.end()) continue;
    Peer& peer = it->second;
    if (r.up) peer.seen_up = true;
    // A peer that was never up has not started yet (a large launch takes a while): only one
    // that was up and went silent is taken over.
    if (peer.up && !r.up && peer.seen_up) {
      // 3.2: the survivor explores what is left, including the other's share, and takes over
      // its slaves.
      ROS_WARN("master_explorer %s: coordinator declared %s down: taking over its share and slaves",
               robot_.c_str(), r.robot.c_str());
      peer.up = false;
      peer.has_target = false;
      planner_->strategy().onEvent(ex::StrategyEvent{
          ex::StrategyEventType::ROBOT_DOWN, r.robot, {}, -1, ros::Time::now().toSec()});
      planner_->strategy().updateMember(ex::TeamMember{r.robot, peer.pose, speed_, false});
      for (const auto& sl : peer_slaves_[r.robot])
        if (std::find(slaves_.begin(), slaves_.end(), sl) == slaves_.end()) slaves_.push_back(sl);
      tasks_dirty_ = true;
      if (state_ == State::DONE || state_ == State::WAITING)
        setState(State::PLANNING, r.robot + " down");
    } else if (!peer.up && r.up) {
      ROS_INFO("master_explorer %s: %s is up again", robot_.c_str(), r.robot.c_str());
      peer.up = true;
      planner_->strategy().updateMember(ex::TeamMember{r.robot, peer.pose, speed_, true});
    }
  }
}

std::vector<ex::Reservation> MasterExplorer::reservations() const {
  std::vector<ex::Reservation> out;
  const ros::Time now = ros::Time::now();
  for (const auto& kv : peer_state_)
    if (kv.second.up && kv.second.has_target &&
        (now - kv.second.ack_received).toSec() <= reservation_timeout_)
      out.push_back(ex::Reservation{kv.first, kv.second.target, coordination_range_});
  return out;
}

void MasterExplorer::sendAcknowledgement(const std::vector<ex::StrategyEvent>& events) {
  if (!client_) return;
  last_ack_sent_ = ros::Time::now();
  Position p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = map_frame_;
  ex::Pose2D pose;
  if (has_target_) {
    p.pose.x = target_.x;
    p.pose.y = target_.y;
  } else if (currentPose(&pose)) {
    p.pose.x = pose.x;
    p.pose.y = pose.y;
  }
  for (const auto& e : events) p.tasks.push_back(toTask(e));
  if (!has_target_) {
    Task rel;
    rel.group = kReleaseGroup;
    rel.master = robot_;
    p.tasks.push_back(rel);
  }
  for (const auto& peer : peers_) {
    if (!peer_state_[peer].up) continue;
    std::string err;
    if (!client_->sendPosition(peer, PositionId::MASTER_DESTINATION, p, &err))
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: acknowledgement to %s refused: %s",
                        robot_.c_str(), peer.c_str(), err.c_str());
  }
}

void MasterExplorer::sendEdgeMap() {
  if (!client_ || (sweep_edges_.obstacles.empty() && sweep_edges_.free_ends.empty())) return;
  EdgeMap m = toEdgeMapMsg(sweep_edges_);
  m.header.stamp = ros::Time::now();
  m.header.frame_id = map_frame_;
  m.resolution = grid_->resolution();
  Position scan_pos;
  scan_pos.header = m.header;
  scan_pos.pose = m.scan_pose;
  for (const auto& peer : peers_) {
    if (!peer_state_[peer].up) continue;
    std::string err;
    if (!client_->sendEdgeMap(peer, m, &err) ||
        !client_->sendPosition(peer, PositionId::SCANNING, scan_pos, &err))
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: edge map to %s refused: %s", robot_.c_str(),
                        peer.c_str(), err.c_str());
  }
}

void MasterExplorer::sendActualPosition() {
  if (!client_) return;
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  Position p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = map_frame_;
  p.pose.x = pose.x;
  p.pose.y = pose.y;
  p.pose.theta = pose.theta;
  for (const auto& peer : peers_) {
    if (!peer_state_[peer].up) continue;
    client_->sendPosition(peer, PositionId::ACTUAL, p, nullptr);
  }
}

void MasterExplorer::recordTask() {
  if (scan_planning_->enabled()) return;  // the view planner chooses the places
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  for (const auto& t : tasks_)
    if (std::hypot(t.place.x - pose.x, t.place.y - pose.y) < task_spacing_) return;
  Task t;
  t.id = next_task_id_++;
  t.place.x = pose.x;
  t.place.y = pose.y;
  t.place.theta = pose.theta;
  t.group = static_cast<uint32_t>(step_);  // exploration step of detection
  t.detection_time = ros::Time::now();
  t.master = robot_;
  t.state = Task::STATE_OPEN;
  tasks_.push_back(t);
  tasks_dirty_ = true;
}

void MasterExplorer::planScanPlaces() {
  // View planning (master_scan_planning.h): places reachable from us and every slave we know.
  if (!scan_planning_->enabled()) return;
  ex::Pose2D me;
  const bool have_me = currentPose(&me);
  std::vector<ex::Point2D> starts;
  if (have_me) starts.push_back({me.x, me.y});
  for (const auto& kv : slave_positions_) starts.push_back(kv.second);
  std::vector<ex::Point2D> robots = starts;
  for (const auto& kv : peer_state_)
    if (kv.second.has_pose) robots.push_back({kv.second.pose.x, kv.second.pose.y});
  if (scan_planning_->update(*grid_, starts, robots, landmarks_, step_, &tasks_, &next_task_id_))
    tasks_dirty_ = true;
  if (!client_ || !have_me || !scan_planning_->peerMessageDue()) return;
  const Position msg = scan_planning_->peerMessage(tasks_, me);
  for (const auto& peer : peers_)
    if (peer_state_[peer].up) client_->sendPosition(peer, PositionId::SCANNING, msg, nullptr);
  scan_planning_->peerMessageSent();
}

void MasterExplorer::sendTasksToSlaves() {
  if (!tasks_dirty_) return;
  tasks_dirty_ = false;
  TaskList list;
  list.header.stamp = ros::Time::now();
  list.header.frame_id = map_frame_;
  list.master = robot_;
  list.strategy = slave_strategy_;
  list.tasks = tasks_;
  std::map<std::string, std::vector<Task>> per_slave;
  if (slave_strategy_ == "centralized" && !slaves_.empty()) {
    // Alg. 5.2 (allocation library): the master computes every slave's list itself.
    std::vector<allocation::AllocTask> at;
    for (const auto& t : tasks_)
      if (t.state != Task::STATE_FAILED)
        at.push_back(
            allocation::AllocTask{t.id, {t.place.x, t.place.y}, t.group, t.detection_time.toSec()});
    std::vector<allocation::AllocSlave> as;
    ex::Pose2D me;
    const bool have_me = currentPose(&me);
    for (const auto& s : slaves_) {
      auto it = slave_positions_.find(s);
      allocation::Point2 p = it != slave_positions_.end()
                                 ? allocation::Point2{it->second.x, it->second.y}
                                 : allocation::Point2{have_me ? me.x : 0.0, have_me ? me.y : 0.0};
      as.push_back(allocation::AllocSlave{s, p, 0.5});
    }
    allocation::AllocationParams ap;
    ap.exploration_start = allocation::Point2{start_pose_.x, start_pose_.y};
    const auto asg = allocation::allocateCentralized(at, as, ap);
    if (!asg.ok()) {
      ROS_WARN("master_explorer %s: centralized allocation failed: %s", robot_.c_str(),
               asg.error.c_str());
    } else {
      for (size_t i = 0; i < slaves_.size(); ++i)
        for (uint32_t id : asg.lists[i])
          for (auto& t : list.tasks)
            if (t.id == id) {
              t.assigned_slave = slaves_[i];
              t.state = Task::STATE_ASSIGNED;
              per_slave[slaves_[i]].push_back(t);
            }
    }
  } else {
    for (const auto& s : slaves_) per_slave[s] = tasks_;
  }
  task_pub_.publish(list);
  if (!client_) return;
  nav_msgs::OccupancyGrid og;
  toGridMsg(*grid_, &og);
  og.header = list.header;
  FeatureMap fb = feature_map_;
  fb.header.frame_id = map_frame_;
  for (const auto& s : slaves_) {
    // Command packet (Fig. 5.3): destination of the slave (ID 2) with the task list, FB, OG.
    Position cmd;
    cmd.header = list.header;
    ex::Pose2D me;
    if (currentPose(&me)) cmd.pose.x = me.x, cmd.pose.y = me.y;
    cmd.tasks = per_slave[s];
    std::string err;
    if (!client_->sendPosition(s, PositionId::SLAVE_DESTINATION, cmd, &err) ||
        !client_->sendFeatureMap(s, fb, &err) || !client_->sendGrid(s, og, &err)) {
      ROS_WARN_THROTTLE(10.0, "master_explorer %s: command packet to %s refused: %s",
                        robot_.c_str(), s.c_str(), err.c_str());
      tasks_dirty_ = true;  // try again later
    }
  }
}

// ------------------------------------------------------------------------------ Fig. 4.6 loop
void MasterExplorer::setState(State s, const std::string& detail) {
  if (s != state_)
    ROS_INFO("master_explorer %s: %s -> %s%s%s", robot_.c_str(),
             stateName(static_cast<int>(state_)), stateName(static_cast<int>(s)),
             detail.empty() ? "" : ": ", detail.c_str());
  const bool changed = s != state_;
  state_ = s;
  detail_ = detail;
  if (changed && s == State::DONE) {  // observers see the grid (and explored share) it is done with
    publishGrid();
    count_wall_ = ros::WallTime();
  }
  if (changed) publishStatus();  // observers see every state change, not only the 1 Hz status
}

void MasterExplorer::stop() { cmd_pub_.publish(geometry_msgs::Twist()); }

void MasterExplorer::startSweep() {
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  sweep_turned_ = 0.0;
  sweep_last_yaw_ = pose.theta;
  captures_done_ = 0;
  sweep_start_ = ros::Time::now();
  sweep_edges_ = ex::EdgeMapData{};
  sweep_edges_.scan_pose = pose;
  setState(State::SWEEPING, "step " + std::to_string(step_));
}

ex::Pose2D MasterExplorer::progressPose(const ex::Pose2D& tf_pose) const {
  // Progress is measured on the odometry (the same messages as the driven time) while it is
  // heard: the tf listener's thread of a starved node may hold a pose seconds old, and a
  // frozen pose looked like a robot that does not move ("stuck").
  return odomFresh() ? odom_pose_ : tf_pose;
}

bool MasterExplorer::odomFresh() const {
  return !last_odom_received_.isZero() && (ros::Time::now() - last_odom_received_).toSec() < 5.0;
}

double MasterExplorer::elapsed(const ros::Time& since, double driven_since) const {
  const ros::Time now = ros::Time::now();
  const double sim = (now - since).toSec();
  // odometry heard within the last 5 s: the driven time (never more than the clock's)
  return odomFresh() ? std::min(sim, driven_s_ - driven_since) : sim;
}

void MasterExplorer::shiftTimers(double gap) {
  // Time in which this node did not run (the clock went on while the machine was busy) is not
  // time in which the robot was commanded: the drivers stop on stale commands.
  const ros::Duration d(gap);
  nav_start_ += d;
  progress_time_ += d;
  if (!blocked_since_.isZero()) blocked_since_ += d;
  if (!sweep_start_.isZero()) sweep_start_ += d;
  ++control_gaps_;
  control_gap_total_ += gap;
  ROS_INFO_THROTTLE(
      10.0,
      "master_explorer %s: control loop late by %.1f s sim (%d times, %.0f s in all): "
      "not counted towards the timeouts",
      robot_.c_str(), gap, control_gaps_, control_gap_total_);
}

void MasterExplorer::onControl(const ros::TimerEvent&) {
  {
    const ros::Time now = ros::Time::now();
    if (!last_control_.isZero() && now > last_control_) {
      const double gap = (now - last_control_).toSec() - 0.1;
      if (gap > control_gap_) shiftTimers(gap);
    }
    last_control_ = now;
  }
  processPendingScans();
  ex::Pose2D pose;
  const bool have_pose = currentPose(&pose);
  if (!have_scan_ || !have_pose) {
    if (state_ != State::WAIT_INPUT) stop();
    return;
  }
  switch (state_) {
    case State::WAIT_INPUT:
      startSweep();
      break;
    case State::SWEEPING: {
      sweep_turned_ += std::fabs(ex::normalizeAngle(pose.theta - sweep_last_yaw_));
      sweep_last_yaw_ = pose.theta;
      // stereo captures at evenly spaced headings (features for E^l and the FB map)
      if (stereo_captures_ > 0 && captures_done_ < stereo_captures_ &&
          sweep_turned_ >= captures_done_ * sweep_angle_ / stereo_captures_) {
        ++captures_done_;
        if (capture_client_.exists()) {
          std_srvs::Trigger srv;
          capture_client_.call(srv);
        }
      }
      const double timeout = sweep_angle_ / sweep_speed_ * 3.0 + 10.0;
      if (sweep_turned_ >= sweep_angle_ || (ros::Time::now() - sweep_start_).toSec() > timeout) {
        stop();
        recordTask();
        sendEdgeMap();
        setState(State::PLANNING, "");
      } else {
        geometry_msgs::Twist t;
        t.angular.z = sweep_speed_;
        cmd_pub_.publish(t);
      }
      break;
    }
    case State::PLANNING:
      if (ros::Time::now() < backup_until_) {  // recovery after getting stuck: back off a little
        geometry_msgs::Twist t;
        t.linear.x = -0.1;
        cmd_pub_.publish(t);
        break;
      }
      plan();
      break;
    case State::NAVIGATING:
      navigate();
      break;
    case State::WAITING:
      stop();
      if (ros::Time::now() >= wait_until_) setState(State::PLANNING, "");
      break;
    case State::DONE:
      stop();
      if (ros::Time::now() >= wait_until_) {  // new regions may arrive with the other's edge maps
        wait_until_ = ros::Time::now() + ros::Duration(10.0);
        plan();
      }
      break;
  }
}

void MasterExplorer::plan() {
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  const bool was_done = state_ == State::DONE;
  ex::StrategyInput in;
  in.self = robot_;
  in.time = ros::Time::now().toSec();
  in.pose = pose;
  in.landmarks = have_landmarks_ ? &landmarks_ : nullptr;  // no feature map: E^l neutral
  in.reservations = reservations();
  for (const auto& kv : peer_state_)
    if (kv.second.has_pose)
      planner_->strategy().updateMember(
          ex::TeamMember{kv.first, kv.second.pose, speed_, kv.second.up});
  if (step_ == 0 && planner_->strategy().team().size() <= 1) {
    std::vector<ex::TeamMember> team{ex::TeamMember{robot_, pose, speed_, true}};
    for (const auto& kv : peer_state_)
      if (kv.second.has_pose)
        team.push_back(ex::TeamMember{kv.first, kv.second.pose, speed_, kv.second.up});
    planner_->strategy().reset(team, robot_);
  }
  last_plan_ = planner_->plan(*grid_, in);
  publishFrontiers(last_plan_);
  const auto& events = last_plan_.decision.events;
  if (last_plan_.region < 0) {
    const bool had_target = has_target_;
    has_target_ = false;
    if (had_target || !events.empty()) sendAcknowledgement(events);
    if (last_plan_.done && !planner_->blacklist().empty() &&
        blacklist_retries_done_ < blacklist_retries_) {
      // Beyond the thesis: targets given up after failures (a robot in the way, a slow driver)
      // are the last regions left: they get another chance before the master is done.
      ++blacklist_retries_done_;
      ROS_WARN(
          "master_explorer %s: no region left but %zu blacklisted targets: trying them again (%d "
          "of %d)",
          robot_.c_str(), planner_->blacklist().size(), blacklist_retries_done_,
          blacklist_retries_);
      planner_->forgiveFailures();
      has_blocked_target_ = false;
      return plan();
    }
    if (last_plan_.done) {
      // Fig. 4.6 "finished": no frontier this robot can reach is left; what is left is said.
      const std::string left = ex::frontierLeft(last_plan_, *planner_).describe();
      if (!was_done) {
        ROS_INFO(
            "master_explorer %s: no reachable frontier left after %d steps: exploration done (%s)",
            robot_.c_str(), step_, left.c_str());
        wait_until_ = ros::Time::now() + ros::Duration(10.0);
      }
      setState(State::DONE, "no reachable frontier: " + left);
    } else {
      wait_until_ = ros::Time::now() + ros::Duration(wait_period_);
      std::string why;
      for (const auto& r : in.reservations)
        why += " " + r.robot + "@(" + std::to_string(r.target.x) + "," +
               std::to_string(r.target.y) + ")";
      if (!was_done)
        setState(State::WAITING, std::to_string(last_plan_.reachable_regions) +
                                     " regions, none for us now; reserved:" + why);
    }
    return;
  }
  has_target_ = true;
  target_ = last_plan_.target;
  ++step_;
  sendAcknowledgement(events);  // Fig. 4.7: send the acknowledgement of the chosen target
  follower_.setPath(last_plan_.path);
  publishPlan(last_plan_.path);
  nav_start_ = ros::Time::now();
  progress_time_ = nav_start_;
  nav_start_driven_ = progress_driven_ = driven_s_;
  progress_pose_ = progressPose(pose);
  blocked_since_ = ros::Time();
  last_progress_check_ = nav_start_;
  nav_budget_ = last_plan_.path_length_m / follower_params_.max_linear * nav_timeout_factor_ + 30.0;
  const auto& e = last_plan_.decision.evaluations[last_plan_.region];
  std::ostringstream os;
  os.precision(3);
  os << "target (" << target_.x << ", " << target_.y << ") E^d " << e.e_d << " E^l " << e.e_l
     << " total " << e.total << ", " << last_plan_.reachable_regions << " regions, path "
     << last_plan_.path_length_m << " m";
  setState(State::NAVIGATING, os.str());
}

void MasterExplorer::fail(const std::string& why) {
  stop();
  planner_->reportFailure(target_);
  ROS_WARN("master_explorer %s: navigation to (%.2f, %.2f) failed (%s)%s", robot_.c_str(),
           target_.x, target_.y, why.c_str(),
           planner_->isBlacklisted(target_) ? ": blacklisted" : ": next best target");
  has_target_ = false;
  follower_.clear();
  setState(State::PLANNING, why);
}

void MasterExplorer::navigate() {
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  const ros::Time now = ros::Time::now();
  std::vector<ex::Point2D> others;
  for (const auto& kv : peer_state_)
    if (kv.second.up && kv.second.has_pose && (now - kv.second.pose_stamp).toSec() < 5.0)
      others.push_back(ex::Point2D{kv.second.pose.x, kv.second.pose.y});
  const ex::FollowerCommand cmd = follower_.update(pose, obstacles_base_, others);
  if (cmd.reached) {
    has_blocked_target_ = false;
    stop();
    startSweep();
    return;
  }
  if ((now - last_progress_check_).toSec() >= 1.0) {
    last_progress_check_ = now;
    // early arrival: the target region has been seen on the way (no frontier cell left there)
    // (regional: the frontier cells around the target only, not the whole 650 x 650 grid)
    const ex::Cell tc = grid_->worldToCell(target_);
    const int r =
        std::max(1, static_cast<int>(std::ceil(early_arrival_radius_ / grid_->resolution())));
    const bool frontier_left = ex::frontierWithin(*grid_, tc, r);
    if (!frontier_left) {
      has_blocked_target_ = false;
      stop();
      follower_.clear();
      setState(State::PLANNING, "target region explored on the way");
      return;
    }
    // the path ahead runs into a newly seen obstacle: plan again (not a failure)
    // (per path cell: the inflated obstacles of traversabilityMask() at that cell only)
    const ex::Cell here = grid_->worldToCell(ex::Point2D{pose.x, pose.y});
    const auto& path = follower_.path();
    for (size_t k = follower_.progressIndex(); k < path.size(); ++k) {
      const ex::Cell c = grid_->worldToCell(path[k]);
      if (std::abs(c.x - here.x) + std::abs(c.y - here.y) <= 3) continue;
      if (grid_->inBounds(c) && grid_->classify(c.x, c.y) != ex::CellClass::UNKNOWN &&
          ex::inflatedObstacleAt(*grid_, inflation_, c)) {
        // Beyond the thesis: a target whose every new path runs into an obstacle (typically a
        // frontier behind a gap narrower than the robot) is given up after a few replans.
        if (has_blocked_target_ &&
            std::hypot(target_.x - blocked_target_.x, target_.y - blocked_target_.y) <= 2.0) {
          ++blocked_replans_;
        } else {
          blocked_replans_ = 1;
        }
        has_blocked_target_ = true;
        blocked_target_ = target_;
        if (blocked_replans_ >= max_blocked_replans_) {
          blocked_replans_ = 0;
          has_blocked_target_ = false;
          while (!planner_->isBlacklisted(target_)) planner_->reportFailure(target_);
          return fail("path blocked " + std::to_string(max_blocked_replans_) + " times in a row");
        }
        stop();
        follower_.clear();
        setState(State::PLANNING, "path blocked by a new obstacle");
        return;
      }
    }
  }
  const ex::Pose2D prog = progressPose(pose);
  if (std::hypot(prog.x - progress_pose_.x, prog.y - progress_pose_.y) > 0.3 || cmd.blocked) {
    progress_pose_ = prog;
    progress_time_ = now;
    progress_driven_ = driven_s_;
  } else if (elapsed(progress_time_, progress_driven_) > stuck_timeout_) {
    backup_until_ = now + ros::Duration(2.0);
    std::ostringstream os;
    os.precision(3);
    os << "stuck: no 0.3 m in " << elapsed(progress_time_, progress_driven_) << " s driven ("
       << (now - progress_time_).toSec() << " s sim), at (" << pose.x << ", " << pose.y << "), cmd "
       << cmd.linear << " m/s " << cmd.angular << " rad/s";
    ROS_WARN("master_explorer %s: %s", robot_.c_str(), os.str().c_str());
    return fail("stuck");
  }
  if (cmd.blocked) {
    if (blocked_since_.isZero()) blocked_since_ = now;
    if ((now - blocked_since_).toSec() > blocked_timeout_) return fail("blocked");
  } else {
    blocked_since_ = ros::Time();
  }
  if (elapsed(nav_start_, nav_start_driven_) > nav_budget_) return fail("timeout");
  geometry_msgs::Twist t;
  t.linear.x = cmd.linear;
  t.angular.z = cmd.angular;
  cmd_pub_.publish(t);
}

// -------------------------------------------------------------------------------- publishing
uint8_t MasterExplorer::stateCode() const {
  switch (state_) {
    case State::WAIT_INPUT:
      return RobotStatus::STATE_IDLE;
    case State::SWEEPING:
      return RobotStatus::STATE_SWEEPING;
    case State::PLANNING:
    case State::WAITING:
      return RobotStatus::STATE_PLANNING;
    case State::NAVIGATING:
      return RobotStatus::STATE_NAVIGATING;
    case State::DONE:
      return RobotStatus::STATE_DONE;
  }
  return RobotStatus::STATE_ERROR;
}

void MasterExplorer::publishStatus() {
  RobotStatus s;
  s.header.stamp = ros::Time::now();
  s.header.frame_id = map_frame_;
  s.robot = robot_;
  s.role = RobotStatus::ROLE_MASTER;
  s.state = stateCode();
  ex::Pose2D pose;
  if (currentPose(&pose)) s.pose.x = pose.x, s.pose.y = pose.y, s.pose.theta = pose.theta;
  s.current_task = static_cast<uint32_t>(step_);
  // explored fraction: open area over the configured area (or the known area when none)
  // (two passes over the grid: recounted at most every grid_wall_period wall s)
  if (count_wall_.isZero() || (ros::WallTime::now() - count_wall_).toSec() >= grid_wall_period_) {
    count_wall_ = ros::WallTime::now();
    open_cells_ = grid_->count(ex::CellClass::OPEN);
    unknown_cells_ = grid_->count(ex::CellClass::UNKNOWN);
  }
  const size_t open = open_cells_;
  const double cell = grid_->resolution() * grid_->resolution();
  const auto& a = strategy_params_.area;
  if (a.valid())
    s.explored_fraction = std::min(1.0, open * cell / ((a.max_x - a.min_x) * (a.max_y - a.min_y)));
  else
    s.explored_fraction =
        static_cast<float>(open) / std::max<size_t>(1, grid_->size() - unknown_cells_);
  s.tasks_total = static_cast<uint32_t>(tasks_.size());
  std::ostringstream os;
  os << stateName(static_cast<int>(state_)) << "; " << detail_;
  if (has_target_) os << "; target " << target_.x << " " << target_.y;
  s.detail = os.str();
  status_pub_.publish(s);
}

void MasterExplorer::publishGrid() {
  last_grid_wall_ = ros::WallTime::now();
  nav_msgs::OccupancyGrid g;
  toGridMsg(*grid_, &g);
  g.header.stamp = ros::Time::now();
  g.header.frame_id = map_frame_;
  grid_pub_.publish(g);
}

void MasterExplorer::onPublish(const ros::TimerEvent&) {
  // 1 Hz sim, but at most every grid_wall_period wall s (each message is ~0.4 MB for every
  // subscriber); a master that is done publishes its final grid at once (setState).
  if (last_grid_wall_.isZero() ||
      (ros::WallTime::now() - last_grid_wall_).toSec() >= grid_wall_period_)
    publishGrid();
  publishStatus();
  if (tasks_dirty_ && !client_) sendTasksToSlaves();
}

void MasterExplorer::publishPlan(const std::vector<ex::Point2D>& path) {
  nav_msgs::Path p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = map_frame_;
  for (const auto& q : path) {
    geometry_msgs::PoseStamped ps;
    ps.header = p.header;
    ps.pose.position.x = q.x;
    ps.pose.position.y = q.y;
    ps.pose.orientation.w = 1.0;
    p.poses.push_back(ps);
  }
  plan_pub_.publish(p);
}

void MasterExplorer::publishFrontiers(const ex::PlanResult& r) {
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(clear);
  const ros::Time now = ros::Time::now();
  for (size_t i = 0; i < r.regions.size(); ++i) {
    const auto& reg = r.regions[i];
    const bool chosen = static_cast<int>(i) == r.region;
    visualization_msgs::Marker cells;
    cells.header.frame_id = map_frame_;
    cells.header.stamp = now;
    cells.ns = "regions";
    cells.id = static_cast<int>(i);
    cells.type = visualization_msgs::Marker::POINTS;
    cells.scale.x = cells.scale.y = grid_->resolution();
    cells.color.g = 1.0;
    cells.color.r = chosen ? 1.0 : 0.0;
    cells.color.a = 1.0;
    cells.pose.orientation.w = 1.0;
    for (const auto& c : reg.cells) {
      const auto w = grid_->cellToWorld(c);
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
    if (i < r.decision.evaluations.size()) {
      const auto& e = r.decision.evaluations[i];
      visualization_msgs::Marker txt = t;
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
      arr.markers.push_back(txt);
    }
  }
  frontier_pub_.publish(arr);
}

}  // namespace exploration_ros
}  // namespace coop_mapping
