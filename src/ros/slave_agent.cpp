// slave_agent: ROS glue around the allocation library (see slave_agent.h).
#include "coop_mapping/ros/slave_agent.h"

#include <nav_msgs/Path.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>

#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/RosiScanStatus.h"
#include "coop_mapping/StartScan.h"
#include "coop_mapping/allocation/scan_heading.h"
#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/allocation_conversions.h"
#include "coop_mapping/ros/coordinator_conversions.h"
#include "coop_mapping/ros/exploration_conversions.h"

namespace coop_mapping {
namespace a = allocation;
namespace ex = exploration;

struct SlaveAgent::Params {
  std::string self;
  std::string coordinator_ns = "team1";  ///< the responder's name (a global namespace)
  std::string master = "master1";
  std::vector<std::string> team;     ///< slaves of this master (priority = order)
  std::vector<std::string> masters;  ///< robots that always have priority (masters)
  std::string distributed_variant = "distributed";
  std::string map_frame = "map";
  std::string base_frame;
  double initial_x = 0.0, initial_y = 0.0, initial_theta = 0.0;
  double sensor_range = 3.0;
  double grid_wait = 3.0;       ///< s to wait for the OG map after the task list
  double peer_wait = 1.0;       ///< s to wait for the peers' positions before allocating
  double scan_duration = 0.0;   ///< 0 = RoSi default
  double scan_timeout = 60.0;   ///< s to wait for rosi/scan_done (then scan again)
  double task_timeout = 300.0;  ///< s from leaving for a task until it is given up
  double replan_after = 3.0;    ///< s blocked before replanning around the other robots
  double goal_search = 1.0;     ///< m around a place to find a reachable cell
  double robot_avoid_radius = 0.7;
  double back_off_time = 2.0;  ///< s of reversing at 0.1 m/s when stuck at an obstacle
  double stuck_time = 6.0;     ///< s without progress while driving = stuck (back off, replan)
  double down_grace = 5.0;     ///< wall s a peer must stay down before its tasks are taken
  std::string frame_pose_topic = "slam/frame_pose";  ///< EKF pose per fused frame ("" = none)
  double scan_pose_wait = 3.0;                       ///< s (sim) a scan waits for its EKF pose
  bool face_landmark = true;       ///< turn to a known landmark before scanning (scan_heading.h)
  double face_timeout = 15.0;      ///< s (sim) at most spent turning
  bool face_task_heading = false;  ///< turn to the task's heading (place.theta) before scanning
  int max_task_attempts = 3;       ///< failed attempts before a task is handed back / reported
  double retry_interval = 30.0;    ///< s (sim) before a failed task is retried without a new grid
  double control_rate = 10.0, status_rate = 2.0, position_period = 1.0;
  ex::TraversabilityParams traversability;
  ex::FollowerParams follower;
  a::NegotiationParams negotiation;
};

namespace {

const char* stateName(int s) {
  static const char* names[] = {"idle", "navigating", "scanning", "done"};
  return names[s];
}

bool finitePose(const ex::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

SlaveAgent::SlaveAgent(ros::NodeHandle nh, ros::NodeHandle pnh)
    : p_(std::make_unique<Params>()), nh_(nh) {
  if (!readParameters(pnh)) {
    ros::requestShutdown();
    return;
  }
  follower_ = ex::PathFollower(p_->follower);
  negotiator_ = std::make_unique<a::Negotiator>(p_->self, p_->negotiation);
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  SlaveLocalization::Params lp;
  lp.self = p_->self;
  lp.map_frame = p_->map_frame;
  lp.base_frame = p_->base_frame;
  lp.frame_pose_topic = p_->frame_pose_topic;
  lp.scan_pose_wait = p_->scan_pose_wait;
  localization_ = std::make_unique<SlaveLocalization>(nh_, lp, tf_buffer_.get());

  client_ = std::make_unique<CoordinatorClient>(nh_, p_->self, p_->coordinator_ns);
  client_->onPosition([this](const std::string& s, protocol::PositionId id, const Position& p) {
    onPosition(s, id, p);
  });
  client_->onGrid([this](const std::string& s, const nav_msgs::OccupancyGrid& g) { onGrid(s, g); });
  client_->onFeatureMap([this](const std::string& s, const FeatureMap& m) {
    // The FB map is for the EKF in localization mode: forwarded to ekf_slam.
    if (s != p_->master) {
      ROS_WARN("slave_agent %s: feature map from %s (not my master) ignored", p_->self.c_str(),
               s.c_str());
      return;
    }
    localization_->onFeatureMap(s, m);
  });
  client_->onTeamStatus([this](const TeamStatus& s) { onTeamStatus(s); });
  client_->onDeliveryFailed([this](const std::string& d, uint64_t seq, const std::string& why) {
    ROS_WARN("slave_agent %s: message %llu to %s failed: %s", p_->self.c_str(),
             static_cast<unsigned long long>(seq), d.c_str(), why.c_str());
  });

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  status_pub_ = nh_.advertise<RobotStatus>("status", 10, true);
  plan_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
  odom_sub_ = nh_.subscribe("odom", 20, &SlaveAgent::onOdom, this);
  laser_sub_ = nh_.subscribe("scan", 5, &SlaveAgent::onLaser, this);
  scan_done_sub_ = nh_.subscribe("rosi/scan_done", 5, &SlaveAgent::onScanDone, this);
  scan_status_sub_ = nh_.subscribe("rosi/scan_status", 5, &SlaveAgent::onScanStatus, this);
  scan_client_ = nh_.serviceClient<StartScan>("rosi/scan");
  control_timer_ =
      nh_.createTimer(ros::Duration(1.0 / p_->control_rate), &SlaveAgent::onControl, this);
  status_timer_ =
      nh_.createTimer(ros::Duration(1.0 / p_->status_rate), &SlaveAgent::onStatusTimer, this);
  position_timer_ =
      nh_.createTimer(ros::Duration(p_->position_period), &SlaveAgent::onPositionTimer, this);
  p_master_name_ = p_->master;
  ok_ = true;
  ROS_INFO("slave_agent %s: master %s, team [%zu slaves], coordinator %s", p_->self.c_str(),
           p_->master.c_str(), p_->team.size(), p_->coordinator_ns.c_str());
}

SlaveAgent::~SlaveAgent() = default;

bool SlaveAgent::readParameters(ros::NodeHandle& pnh) {
  Params& p = *p_;
  // nh_'s namespace, not ros::this_node's: as a nodelet the process is the manager.
  const std::string ns = robotNameFromNamespace(nh_.getNamespace());
  pnh.param<std::string>("robot_name", p.self, ns.empty() ? "slave1" : ns);
  pnh.param<std::string>("coordinator_ns", p.coordinator_ns, p.coordinator_ns);
  pnh.param<std::string>("master", p.master, p.master);
  pnh.param("team", p.team, std::vector<std::string>{});
  pnh.param("masters", p.masters, std::vector<std::string>{"master1", "master2"});
  pnh.param<std::string>("distributed_variant", p.distributed_variant, p.distributed_variant);
  pnh.param<std::string>("map_frame", p.map_frame, p.map_frame);
  pnh.param<std::string>("base_frame", p.base_frame, prefixedFrame(p.self, "base_link"));
  std::vector<double> init;
  pnh.param("initial_pose", init, std::vector<double>{0.0, 0.0, 0.0});
  pnh.param("sensor_range", p.sensor_range, p.sensor_range);
  pnh.param("grid_wait", p.grid_wait, p.grid_wait);
  pnh.param("peer_wait", p.peer_wait, p.peer_wait);
  pnh.param("scan_duration", p.scan_duration, p.scan_duration);
  pnh.param("scan_timeout", p.scan_timeout, p.scan_timeout);
  pnh.param("task_timeout", p.task_timeout, p.task_timeout);
  pnh.param("replan_after", p.replan_after, p.replan_after);
  pnh.param("goal_search", p.goal_search, p.goal_search);
  pnh.param("robot_avoid_radius", p.robot_avoid_radius, p.robot_avoid_radius);
  pnh.param("control_rate", p.control_rate, p.control_rate);
  pnh.param("status_rate", p.status_rate, p.status_rate);
  pnh.param("position_period", p.position_period, p.position_period);
  pnh.param("robot_radius", p.traversability.robot_radius, 0.65);
  pnh.param("comfort_clearance", p.traversability.comfort_clearance, 0.9);
  pnh.param("clearance_cost", p.traversability.clearance_cost, 3.0);
  pnh.param("unknown_traversable", p.traversability.unknown_traversable, false);
  pnh.param("footprint_clear_radius", p.traversability.footprint_radius, 0.5);
  pnh.param("max_linear", p.follower.max_linear, p.follower.max_linear);
  pnh.param("max_angular", p.follower.max_angular, p.follower.max_angular);
  pnh.param("lookahead", p.follower.lookahead, p.follower.lookahead);
  pnh.param("goal_tolerance", p.follower.goal_tolerance, p.follower.goal_tolerance);
  pnh.param("obstacle_stop", p.follower.obstacle_stop, p.follower.obstacle_stop);
  pnh.param("robot_stop", p.follower.robot_stop, p.follower.robot_stop);
  pnh.param("front_half_width", p.follower.front_half_width, p.follower.front_half_width);
  pnh.param("back_off_time", p.back_off_time, p.back_off_time);
  pnh.param("stuck_time", p.stuck_time, p.stuck_time);
  pnh.param("down_grace", p.down_grace, p.down_grace);
  pnh.param<std::string>("frame_pose_topic", p.frame_pose_topic, p.frame_pose_topic);
  pnh.param("scan_pose_wait", p.scan_pose_wait, p.scan_pose_wait);
  pnh.param("face_landmark", p.face_landmark, p.face_landmark);
  pnh.param("face_timeout", p.face_timeout, p.face_timeout);
  pnh.param("face_task_heading", p.face_task_heading, p.face_task_heading);
  pnh.param("max_task_attempts", p.max_task_attempts, p.max_task_attempts);
  pnh.param("retry_interval", p.retry_interval, p.retry_interval);
  pnh.param("resend_interval", p.negotiation.resend_interval, p.negotiation.resend_interval);
  pnh.param("quiet_time", p.negotiation.quiet_time, p.negotiation.quiet_time);
  pnh.param("idle_handover", p.negotiation.idle_handover, p.negotiation.idle_handover);
  pnh.param("handover_slack", p.negotiation.handover_slack, p.negotiation.handover_slack);

  std::string err;
  if (init.size() != 3 || !std::isfinite(init[0]) || !std::isfinite(init[1]) ||
      !std::isfinite(init[2]))
    err = "~initial_pose must be [x, y, theta] (finite)";
  else if (!(p.control_rate > 0) || !(p.status_rate > 0) || !(p.position_period > 0))
    err = "~control_rate, ~status_rate and ~position_period must be > 0";
  else if (!(p.sensor_range >= 0) || !(p.scan_timeout > 0) || !(p.task_timeout > 0))
    err = "~sensor_range >= 0, ~scan_timeout > 0 and ~task_timeout > 0 required";
  else if (!(p.stuck_time > 0) || !(p.back_off_time >= 0))
    err = "~stuck_time > 0 and ~back_off_time >= 0 required";
  else if (!(p.negotiation.handover_slack >= 0))
    err = "~handover_slack must be >= 0 (m)";
  else if (!(p.scan_pose_wait >= 0))
    err = "~scan_pose_wait must be >= 0 (s)";
  else if (p.max_task_attempts < 1 || !(p.retry_interval >= 0))
    err = "~max_task_attempts >= 1 and ~retry_interval >= 0 (s) required";
  else if (!a::parseStrategy(p.distributed_variant) ||
           (p.distributed_variant != "distributed" && p.distributed_variant != "distributed_v1"))
    err = "~distributed_variant must be distributed or distributed_v1, not '" +
          p.distributed_variant + "'";
  if (!err.empty()) {
    ROS_FATAL("slave_agent %s: %s", p.self.c_str(), err.c_str());
    return false;
  }
  p.initial_x = init[0];
  p.initial_y = init[1];
  p.initial_theta = init[2];
  if (std::find(p.team.begin(), p.team.end(), p.self) == p.team.end()) {
    if (!p.team.empty())
      ROS_WARN("slave_agent %s: ~team does not list this slave; adding it", p.self.c_str());
    p.team.push_back(p.self);
  }
  p.negotiation.alloc.sensor_range = p.sensor_range;
  p.negotiation.strategy = *a::parseStrategy(p.distributed_variant);
  p.negotiation.alloc.cost = [this](const a::Point2& x, const a::Point2& y) {
    return travelCost(x, y);
  };
  return true;
}

// ------------------------------------------------------------------------------------------
// Localization: map -> base_link from tf (ekf_slam in localization mode publishes map ->
// <ns>/odom against the master's feature map); without it, initial_pose (+) odometry.
// ------------------------------------------------------------------------------------------
bool SlaveAgent::currentPose(ex::Pose2D* pose) {
  std::string source;
  try {
    const auto t = tf_buffer_->lookupTransform(p_->map_frame, p_->base_frame, ros::Time(0));
    pose->x = t.transform.translation.x;
    pose->y = t.transform.translation.y;
    pose->theta = tf2::getYaw(t.transform.rotation);
    source = "tf";
  } catch (const tf2::TransformException&) {
    if (!odom_) return false;
    // The odom origin in the map: the known start pose (initialpose) or ~initial_pose.
    double ix = p_->initial_x, iy = p_->initial_y, ith = p_->initial_theta;
    const bool known = localization_->initialPose(&ix, &iy, &ith);
    const auto& o = odom_->pose.pose;
    const double c = std::cos(ith), s = std::sin(ith);
    pose->x = ix + c * o.position.x - s * o.position.y;
    pose->y = iy + s * o.position.x + c * o.position.y;
    pose->theta = ex::normalizeAngle(ith + tf2::getYaw(o.orientation));
    source = known ? "odom+initialpose" : "odom";
  }
  if (!finitePose(*pose)) return false;
  if (source != pose_source_) {
    if (source == "tf")
      ROS_INFO("slave_agent %s: localization from tf %s -> %s (EKF localization mode)",
               p_->self.c_str(), p_->map_frame.c_str(), p_->base_frame.c_str());
    else
      ROS_WARN(
          "slave_agent %s: no tf %s -> %s; localizing by odometry from %s -- no EKF "
          "correction",
          p_->self.c_str(), p_->map_frame.c_str(), p_->base_frame.c_str(),
          source == "odom" ? "~initial_pose" : "the initialpose");
    pose_source_ = source;
  }
  return true;
}

void SlaveAgent::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& q = msg->pose.pose.orientation;
  if (!std::isfinite(msg->pose.pose.position.x) || !std::isfinite(msg->pose.pose.position.y) ||
      !std::isfinite(q.x + q.y + q.z + q.w)) {
    ROS_WARN_THROTTLE(5.0, "slave_agent %s: odometry with a non-finite pose ignored",
                      p_->self.c_str());
    return;
  }
  odom_ = *msg;
}

void SlaveAgent::onLaser(const sensor_msgs::LaserScan::ConstPtr& msg) {
  if (!laser_offset_known_) {
    try {
      const auto t =
          tf_buffer_->lookupTransform(p_->base_frame, msg->header.frame_id, ros::Time(0));
      laser_offset_x_ = t.transform.translation.x;
      laser_offset_known_ = true;
    } catch (const tf2::TransformException&) {
      laser_offset_x_ = 0.0;  // until the robot description is up
    }
  }
  obstacles_.clear();
  for (size_t i = 0; i < msg->ranges.size(); ++i) {
    const float r = msg->ranges[i];
    if (!std::isfinite(r) || r < msg->range_min || r >= msg->range_max) continue;
    const double ang = msg->angle_min + static_cast<double>(i) * msg->angle_increment;
    obstacles_.push_back({laser_offset_x_ + r * std::cos(ang), r * std::sin(ang)});
  }
}

// ------------------------------------------------------------------------------------------
// Command packet and negotiation
// ------------------------------------------------------------------------------------------
void SlaveAgent::onPosition(const std::string& source, protocol::PositionId id, const Position& p) {
  if (id == protocol::PositionId::ACTUAL) {
    if (std::isfinite(p.pose.x) && std::isfinite(p.pose.y)) {
      robot_positions_[source] = {p.pose.x, p.pose.y};
      robot_seen_[source] = ros::Time::now();
      negotiator_->setPeerPosition(source, {p.pose.x, p.pose.y});
    }
    return;
  }
  const bool from_peer = std::find(p_->team.begin(), p_->team.end(), source) != p_->team.end();
  if (source == p_->master && id == protocol::PositionId::SLAVE_DESTINATION) {
    // The command (Fig. 5.3): the task list; the FB and OG maps follow.
    pending_command_.clear();
    for (const Task& t : p.tasks) {
      if (!std::isfinite(t.place.x) || !std::isfinite(t.place.y)) {
        ROS_WARN("slave_agent %s: task %u with a non-finite place dropped", p_->self.c_str(), t.id);
        continue;
      }
      if (t.state == Task::STATE_DONE || t.state == Task::STATE_FAILED) continue;  // finished
      pending_command_.push_back(t);
    }
    command_time_ = ros::Time::now();
    command_pending_ = true;
    ROS_INFO("slave_agent %s: command from %s with %zu tasks", p_->self.c_str(), source.c_str(),
             pending_command_.size());
    return;
  }
  if (from_peer) {
    std::string err;
    const auto m = fromPosition(source, p_->self, id, p, &err);
    if (!m) {
      ROS_WARN("slave_agent %s: bad message from %s: %s", p_->self.c_str(), source.c_str(),
               err.c_str());
      return;
    }
    ROS_DEBUG("slave_agent %s: negotiation %d from %s seq %llu, %zu tasks", p_->self.c_str(),
              static_cast<int>(m->type), source.c_str(), static_cast<unsigned long long>(m->seq),
              m->task_ids.size());
    negotiator_->receive(*m, ros::Time::now().toSec());
    if (m->type == a::AllocationMessage::Type::HANDOVER && m->assignee == p_->self)
      for (uint32_t tid : m->task_ids)
        if (handed_to_me_.insert(tid).second)
          ROS_INFO("slave_agent %s: %s handed me task %u (I was idle)", p_->self.c_str(),
                   source.c_str(), tid);
    return;
  }
  ROS_WARN("slave_agent %s: unexpected position id %d from %s ignored", p_->self.c_str(),
           static_cast<int>(id), source.c_str());
}

void SlaveAgent::onGrid(const std::string& source, const nav_msgs::OccupancyGrid& g) {
  if (source != p_->master) {
    ROS_WARN("slave_agent %s: grid from %s (not my master) ignored", p_->self.c_str(),
             source.c_str());
    return;
  }
  // The coordinator's message check (sizes, finite origin) and the exploration conversion.
  std::string err;
  auto grid = checkMessage(g) ? std::nullopt : exploration_ros::fromGridMsg(g, &err);
  if (!grid) {
    const auto why = checkMessage(g);
    ROS_WARN("slave_agent %s: grid from %s (%ux%u, %zu cells) ignored: %s", p_->self.c_str(),
             source.c_str(), g.info.width, g.info.height, g.data.size(),
             why ? why->c_str() : err.c_str());
    return;
  }
  const ex::GridParams gp = grid->params();
  grid_ = std::move(*grid);
  dt_cache_.clear();
  ++grid_seq_;  // a map update: failed tasks may be reachable now (startNextTask)
  ROS_INFO("slave_agent %s: grid %dx%d at %.2f m from %s", p_->self.c_str(), gp.width, gp.height,
           gp.resolution, source.c_str());
}

void SlaveAgent::onTeamStatus(const TeamStatus& status) {
  // A down report must hold for ~down_grace (wall time, like the coordinator's own timeouts)
  // before the peer's tasks are taken over: an overloaded robot may miss a VERIFY or two.
  const ros::WallTime now = ros::WallTime::now();
  // Our master declared down (3.2): the surviving master takes over its slaves; our results
  // go to it. A master never seen up has not started yet.
  for (const auto& r : status.robots) {
    if (r.robot != p_->master) continue;
    if (r.up) {
      master_seen_up_ = true;
      master_down_since_ = ros::WallTime();
      if (!relay_master_.empty()) {
        ROS_WARN("slave_agent %s: master %s is up again; results go to it", p_->self.c_str(),
                 p_->master.c_str());
        relay_master_.clear();
      }
      continue;
    }
    if (!master_seen_up_ || !relay_master_.empty()) continue;
    if (master_down_since_.isZero()) master_down_since_ = now;
    if ((now - master_down_since_).toSec() < p_->down_grace) continue;
    std::string survivor;
    for (const auto& m : p_->masters) {
      if (m == p_->master) continue;
      const bool up = std::any_of(status.robots.begin(), status.robots.end(),
                                  [&](const RobotLiveness& l) { return l.robot == m && l.up; });
      if (up || survivor.empty()) survivor = m;
      if (up) break;
    }
    if (survivor.empty()) continue;
    relay_master_ = survivor;
    ROS_WARN("slave_agent %s: master %s is down; results go to %s now (%zu recent scans again)",
             p_->self.c_str(), p_->master.c_str(), survivor.c_str(), recent_scans_.size());
    for (const auto& sc : recent_scans_) {
      std::string err;
      if (!client_->sendScan(survivor, sc, &err))
        ROS_ERROR("slave_agent %s: sending scan of task %u to %s refused: %s", p_->self.c_str(),
                  sc.task_id, survivor.c_str(), err.c_str());
    }
  }
  if (!negotiator_->started()) return;
  for (const auto& r : status.robots) {
    if (r.robot == p_->self ||
        std::find(p_->team.begin(), p_->team.end(), r.robot) == p_->team.end())
      continue;
    if (r.up) {
      down_since_.erase(r.robot);
      if (!negotiator_->live().count(r.robot)) {
        ROS_WARN("slave_agent %s: %s is up again", p_->self.c_str(), r.robot.c_str());
        negotiator_->peerUp(r.robot, ros::Time::now().toSec());
      }
      continue;
    }
    auto it = down_since_.emplace(r.robot, now).first;
    if (!negotiator_->live().count(r.robot) || (now - it->second).toSec() < p_->down_grace)
      continue;
    ROS_WARN("slave_agent %s: %s is down; taking over its open tasks", p_->self.c_str(),
             r.robot.c_str());
    negotiator_->peerDown(r.robot, ros::Time::now().toSec());
  }
}

void SlaveAgent::maybeStartCommand(const ros::Time& now) {
  if (!command_pending_) return;
  const double waited = (now - command_time_).toSec();
  if (!grid_ && waited < p_->grid_wait) return;
  // Wait a little for the peers' actual positions (the prediction needs them).
  bool peers_known = true;
  for (const auto& s : p_->team)
    if (s != p_->self && !robot_positions_.count(s)) peers_known = false;
  if (!peers_known && waited < p_->peer_wait) return;
  ex::Pose2D pose;
  if (!currentPose(&pose)) {
    ROS_WARN_THROTTLE(5.0, "slave_agent %s: no pose yet (no odom, no tf); waiting",
                      p_->self.c_str());
    return;
  }
  command_pending_ = false;
  if (!grid_)
    ROS_WARN("slave_agent %s: no grid received; driving straight to the places", p_->self.c_str());

  std::vector<a::AllocTask> tasks;
  std::vector<uint32_t> mine;
  bool centralized = !pending_command_.empty();
  for (const Task& t : pending_command_) {
    if (t.assigned_slave.empty()) centralized = false;
    if (t.assigned_slave == p_->self) mine.push_back(t.id);
    if (auto at = toAllocTask(t)) tasks.push_back(*at);
    tasks_[t.id] = t;
  }
  std::vector<a::AllocSlave> team;
  for (const auto& s : p_->team) {
    a::AllocSlave as;
    as.name = s;
    if (s == p_->self) {
      as.position = {pose.x, pose.y};
    } else {
      auto it = robot_positions_.find(s);
      as.position = it != robot_positions_.end() ? it->second : a::Point2{pose.x, pose.y};
    }
    team.push_back(as);
  }
  const double t = now.toSec();
  std::string err;
  const bool started = centralized ? negotiator_->startWithList(tasks, team, mine, t, &err)
                                   : negotiator_->start(tasks, team, t, &err);
  if (!started) {
    ROS_ERROR("slave_agent %s: task list rejected: %s", p_->self.c_str(), err.c_str());
    return;
  }
  ROS_INFO("slave_agent %s: %s strategy, %zu tasks in the list, %zu mine", p_->self.c_str(),
           centralized ? "centralized" : p_->distributed_variant.c_str(), tasks.size(),
           negotiator_->openTasks().size());
  if (state_ == State::DONE) state_ = State::IDLE;
}

void SlaveAgent::flushNegotiator(double now) {
  for (const auto& m : negotiator_->poll(now)) {
    protocol::PositionId id;
    const Position pos = toPosition(m, &id);
    std::string err;
    ROS_DEBUG("slave_agent %s: negotiation %d to %s seq %llu, %zu tasks", p_->self.c_str(),
              static_cast<int>(m.type), m.to.c_str(), static_cast<unsigned long long>(m.seq),
              m.task_ids.size());
    if (!client_->sendPosition(m.to, id, pos, &err))
      ROS_WARN_THROTTLE(5.0, "slave_agent %s: send to %s refused: %s", p_->self.c_str(),
                        m.to.c_str(), err.c_str());
  }
}

void SlaveAgent::onPositionTimer(const ros::TimerEvent&) {
  ex::Pose2D pose;
  if (!currentPose(&pose)) return;
  negotiator_->setPosition({pose.x, pose.y});
  Position p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = p_->map_frame;
  p.pose.x = pose.x;
  p.pose.y = pose.y;
  p.pose.theta = pose.theta;
  // To the team and the master it works for now (the survivor once its own master is down:
  // positions to a dead master would wait in its responder until message_ttl and be lost).
  std::vector<std::string> to = p_->team;
  to.push_back(masterNow());
  for (const auto& r : to) {
    if (r == p_->self) continue;
    if (negotiator_->started() && r != p_->master && !negotiator_->live().count(r)) continue;
    client_->sendPosition(r, protocol::PositionId::ACTUAL, p);
  }
}

// ------------------------------------------------------------------------------------------
// Planning on the received grid (distance transform, eq. 4.1 / 4.2)
// ------------------------------------------------------------------------------------------
const ex::DistanceTransform* SlaveAgent::transformFrom(const ex::Cell& c) {
  if (!grid_ || !grid_->inBounds(c)) return nullptr;
  const int key = grid_->index(c.x, c.y);
  auto it = dt_cache_.find(key);
  if (it != dt_cache_.end()) return &it->second;
  if (dt_cache_.size() > 64) dt_cache_.clear();
  ex::DistanceTransform& dt = dt_cache_[key];
  dt.compute(*grid_, p_->traversability, {c});
  return &dt;
}

namespace {
/// The reachable cell within `radius` of `goal` with the lowest transform value.
std::optional<ex::Cell> reachableNear(const ex::OccupancyGrid& grid,
                                      const ex::DistanceTransform& dt, const ex::Cell& goal,
                                      double radius) {
  if (dt.reachable(goal)) return goal;
  const int r = static_cast<int>(std::ceil(radius / grid.resolution()));
  std::optional<ex::Cell> best;
  double best_v = 0.0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const ex::Cell c{goal.x + dx, goal.y + dy};
      if (!dt.reachable(c)) continue;
      const double v = dt.value(c) + std::hypot(dx, dy);
      if (!best || v < best_v) {
        best = c;
        best_v = v;
      }
    }
  return best;
}
}  // namespace

double SlaveAgent::travelCost(const a::Point2& x, const a::Point2& y) {
  if (!grid_) return a::euclidean(x, y);
  const ex::Cell cx = grid_->worldToCell({x.x, x.y}), cy = grid_->worldToCell({y.x, y.y});
  const ex::DistanceTransform* dt = transformFrom(cx);
  if (!dt) return a::euclidean(x, y);
  const auto c = reachableNear(*grid_, *dt, cy, p_->goal_search);
  if (!c) return std::numeric_limits<double>::infinity();
  return dt->cost(*c, grid_->resolution());
}

bool SlaveAgent::planTo(const ex::Pose2D& pose, const a::Point2& goal, bool avoid_robots) {
  std::vector<ex::Point2D> path;
  if (!grid_) {
    path.push_back({goal.x, goal.y});
  } else {
    const ex::Cell start = grid_->worldToCell({pose.x, pose.y});
    ex::DistanceTransform dt;
    std::vector<uint8_t> blocked = ex::traversabilityMask(*grid_, p_->traversability);
    ex::releaseFootprint(*grid_, start, p_->traversability.footprint_radius, p_->traversability,
                         &blocked);
    ex::releaseAround(*grid_, start, p_->traversability.robot_radius, &blocked);
    if (avoid_robots) {
      // Replanning around the other robots (they block a corridor or scan on the path).
      const int r = static_cast<int>(std::ceil(p_->robot_avoid_radius / grid_->resolution()));
      for (const auto& kv : robot_positions_) {
        if (kv.first == p_->self) continue;
        const ex::Cell c = grid_->worldToCell({kv.second.x, kv.second.y});
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx)
            if (dx * dx + dy * dy <= r * r && grid_->inBounds(c.x + dx, c.y + dy))
              blocked[grid_->index(c.x + dx, c.y + dy)] = 1;
      }
    }
    if (grid_->inBounds(start)) blocked[grid_->index(start.x, start.y)] = 0;
    dt.compute(grid_->width(), grid_->height(), blocked, {start});
    const auto g = reachableNear(*grid_, dt, grid_->worldToCell({goal.x, goal.y}), goal_radius_);
    if (!g) return false;
    const auto cells = ex::simplifyPath(dt.pathTo(*g, pose.theta));
    if (cells.empty()) return false;
    // The turning points: the follower projects onto the polyline, so no resampling.
    path = ex::cellsToWorld(*grid_, cells);
  }
  follower_.setPath(path);
  nav_msgs::Path msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = p_->map_frame;
  for (const auto& q : path) {
    geometry_msgs::PoseStamped ps;
    ps.header = msg.header;
    ps.pose.position.x = q.x;
    ps.pose.position.y = q.y;
    ps.pose.orientation.w = 1.0;
    msg.poses.push_back(ps);
  }
  plan_pub_.publish(msg);
  return true;
}

// ------------------------------------------------------------------------------------------
// Execution
// ------------------------------------------------------------------------------------------
int SlaveAgent::priorityOf(const std::string& robot) const {
  if (std::find(p_->masters.begin(), p_->masters.end(), robot) != p_->masters.end()) return -1;
  auto it = std::find(p_->team.begin(), p_->team.end(), robot);
  return it == p_->team.end() ? 1000 : static_cast<int>(it - p_->team.begin());
}

std::vector<ex::Point2D> SlaveAgent::higherPriorityRobots() const {
  // Yield rule: stop for robots of higher priority ahead (masters first, then the team
  // order); lower-priority robots stop for us. A robot that stays in the way is avoided by
  // replanning (replan_after).
  std::vector<ex::Point2D> out;
  const int mine = priorityOf(p_->self);
  const ros::Time now = ros::Time::now();
  for (const auto& kv : robot_positions_) {
    if (kv.first == p_->self || priorityOf(kv.first) >= mine) continue;
    auto seen = robot_seen_.find(kv.first);
    if (seen != robot_seen_.end() && (now - seen->second).toSec() > 5.0 * p_->position_period)
      continue;  // stale
    out.push_back({kv.second.x, kv.second.y});
  }
  return out;
}

void SlaveAgent::stop() { cmd_pub_.publish(geometry_msgs::Twist()); }

void SlaveAgent::startNextTask(const ex::Pose2D& pose) {
  const ros::Time now = ros::Time::now();
  // Own open tasks: never tried (fresh), failed and due for a retry, failed and waiting.
  std::vector<uint32_t> fresh, due;
  std::optional<uint32_t> waiting;
  for (uint32_t id : negotiator_->openTasks()) {
    if (std::find(failed_.begin(), failed_.end(), id) != failed_.end()) continue;
    if (given_up_.count(id)) {
      // Handed back to us after we gave it up (the peer could not do it either): final.
      giveUp(id, "handed back again");
      continue;
    }
    const auto r = retries_.find(id);
    if (r == retries_.end()) {
      fresh.push_back(id);
    } else if (r->second.grid_seq != grid_seq_ || now < r->second.failed_at ||
               (now - r->second.failed_at).toSec() >= p_->retry_interval) {
      due.push_back(id);
    } else if (!waiting) {
      waiting = id;
    }
  }
  // Retries come after the other tasks.
  const std::vector<uint32_t>& open = fresh.empty() ? due : fresh;
  if (open.empty()) {
    if (waiting) {
      detail_ =
          "waiting to retry task " + std::to_string(*waiting) + " (" + retries_[*waiting].why + ")";
      if (state_ == State::DONE) state_ = State::IDLE;
      return;
    }
    if (negotiator_->started() && state_ != State::DONE && negotiator_->settled()) {
      ROS_INFO("slave_agent %s: no task left (%u done)", p_->self.c_str(), tasks_done_);
      state_ = State::DONE;
    }
    return;
  }
  // "The slaves perform the tasks in an order taking into account the navigation cost".
  const auto route =
      a::orderRoute({pose.x, pose.y}, negotiator_->tasks(), open,
                    [this](const a::Point2& x, const a::Point2& y) { return travelCost(x, y); });
  const uint32_t id = route.front();
  const auto it = tasks_.find(id);
  if (it == tasks_.end()) return;
  if (const auto r = retries_.find(id); r != retries_.end()) {
    ++retries_started_;
    ROS_WARN(
        "slave_agent %s: retrying task %u (attempt %d of %d, goal within %.1f m; last "
        "failure: %s; %s)",
        p_->self.c_str(), id, r->second.attempts + 1, p_->max_task_attempts,
        p_->goal_search * (r->second.attempts + 1), r->second.why.c_str(),
        r->second.grid_seq != grid_seq_ ? "the map was updated since" : "retry_interval passed");
  }
  current_ = id;
  goal_ = {it->second.place.x, it->second.place.y};
  // Attempt k searches k x goal_search around the place for a reachable cell: the place may
  // lie in cells the first grid has as unknown or blocked (where the master stood, a robot
  // parked on it); a scan from nearby still covers it (RoSi sees 8 m).
  goal_radius_ = p_->goal_search * (retries_.count(id) ? retries_[id].attempts + 1 : 1);
  task_start_ = ros::Time::now();
  progress_time_ = task_start_;
  progress_pose_ = pose;
  blocked_ = false;
  scan_attempts_ = 0;
  faced_ = false;
  face_heading_.reset();
  scan_retry_at_ = ros::Time();
  scan_first_try_ = ros::Time();
  if (!planTo(pose, goal_, false) && !planTo(pose, goal_, true)) {
    finishTask(false, "no path");
    return;
  }
  state_ = State::NAVIGATING;
  ROS_INFO("slave_agent %s: task %u at (%.2f, %.2f)", p_->self.c_str(), id, goal_.x, goal_.y);
}

bool SlaveAgent::turnToLandmark(const ex::Pose2D& pose, const ros::Time& now) {
  // RoSi sees features 2-8 m away in a 100 deg cone ahead (Alg. 6.4): face a known landmark
  // so the EKF gets a correction from this scan (scan_heading.h). True while turning.
  // The task's heading first: the master's view planner chose the place for what the RoSi
  // cone sees in that direction (master_scan_planning.h); it favours headings facing landmarks.
  if (p_->face_task_heading && !face_heading_ && face_start_ != task_start_ && current_) {
    const auto it = tasks_.find(*current_);
    if (it != tasks_.end() && std::isfinite(it->second.place.theta)) {
      face_start_ = task_start_;  // once per place
      face_heading_ = it->second.place.theta;
      face_turn_start_ = now;
      ROS_INFO("slave_agent %s: turning from %.2f to the task's heading %.2f rad before the scan",
               p_->self.c_str(), pose.theta, *face_heading_);
    }
  }
  if (!face_heading_ && (!p_->face_landmark || localization_->landmarks().empty() || !grid_)) {
    faced_ = true;
    return false;
  }
  if (!face_heading_ && face_start_ != task_start_) {
    face_start_ = task_start_;  // once per place
    const auto& g = *grid_;
    const auto visible = [&g](const a::Point2& from, const a::Point2& to) {
      // Free cells along the ray, up to 0.3 m short of the landmark (it sits in a wall).
      const double d = std::hypot(to.x - from.x, to.y - from.y);
      const double step = 0.5 * g.resolution();
      for (double s = 0.0; s < d - 0.3; s += step) {
        const ex::Cell c =
            g.worldToCell({from.x + (to.x - from.x) * s / d, from.y + (to.y - from.y) * s / d});
        if (!g.inBounds(c) || g.classify(c.x, c.y) == ex::CellClass::OCCUPIED) return false;
      }
      return true;
    };
    face_heading_ =
        a::scanHeading({pose.x, pose.y}, pose.theta, localization_->landmarks(), visible);
    if (face_heading_)
      ROS_INFO(
          "slave_agent %s: turning from %.2f to %.2f rad to face a known landmark before "
          "the scan",
          p_->self.c_str(), pose.theta, *face_heading_);
    face_turn_start_ = now;
  }
  if (!face_heading_) {
    faced_ = true;
    return false;
  }
  const double err = ex::normalizeAngle(*face_heading_ - pose.theta);
  if (std::fabs(err) < 0.08 || (now - face_turn_start_).toSec() > p_->face_timeout) {
    faced_ = true;
    face_heading_.reset();
    return false;
  }
  geometry_msgs::Twist tw;
  const double w = std::min(p_->follower.max_angular, std::max(0.25, 1.5 * std::fabs(err)));
  tw.angular.z = err > 0 ? w : -w;
  cmd_pub_.publish(tw);
  progress_time_ = now;  // turning on the spot is progress
  return true;
}

void SlaveAgent::startScan() {
  StartScan srv;
  srv.request.task_id = *current_;
  srv.request.duration = p_->scan_duration;
  const ros::Time now = ros::Time::now();
  if (scan_first_try_.isZero()) scan_first_try_ = now;
  if (!scan_client_.exists() || !scan_client_.call(srv) || !srv.response.accepted) {
    // Refused (e.g. the scanner still finishing a lagging turn): ask again every 2 s for up
    // to scan_timeout; only accepted scans count as attempts.
    ROS_WARN("slave_agent %s: rosi/scan for task %u refused: %s", p_->self.c_str(), *current_,
             srv.response.message.c_str());
    if ((now - scan_first_try_).toSec() > p_->scan_timeout)
      finishTask(false, "RoSi scan refused");
    else
      scan_retry_at_ = now + ros::Duration(2.0);
    return;
  }
  ++scan_attempts_;
  scan_start_ = ros::Time::now();
  scan_id_ = srv.response.scan_id;
  state_ = State::SCANNING;
}

void SlaveAgent::onScanStatus(const RosiScanStatus::ConstPtr& msg) {
  // rosi_capture publishes a partial or failed scan only here (not on rosi/scan_done): scan
  // again right away instead of waiting for scan_timeout.
  if (state_ != State::SCANNING || !current_ || msg->complete || msg->task_id != *current_ ||
      msg->scan_id != scan_id_)
    return;
  ROS_WARN("slave_agent %s: RoSi scan %u of task %u incomplete (%s)%s", p_->self.c_str(),
           msg->scan_id, msg->task_id, msg->message.c_str(),
           scan_attempts_ < 3 ? "; scanning again" : "; giving the task up");
  if (scan_attempts_ < 3) {
    // At the place (the follower has no path left): the control loop scans again once the
    // scanner had a moment to finish its turn.
    state_ = State::NAVIGATING;
    scan_retry_at_ = ros::Time::now() + ros::Duration(2.0);
  } else {
    finishTask(false, "RoSi scan incomplete");
  }
}

void SlaveAgent::onScanDone(const ScanResult::ConstPtr& msg) {
  if (state_ != State::SCANNING || !current_ || msg->task_id != *current_) {
    ROS_WARN("slave_agent %s: scan result for task %u not expected; ignored", p_->self.c_str(),
             msg->task_id);
    return;
  }
  if (pending_scan_) return;  // a second result of the same scan
  pending_scan_ = *msg;
  pending_scan_since_ = ros::Time::now();
  sendPendingScan(pending_scan_since_);
}

void SlaveAgent::sendPendingScan(const ros::Time& now) {
  // The scanning pose is the EKF pose corrected by this scan's own RoSi features (ekf_slam's
  // frame pose at the scan stamp); without an EKF, the tf pose rosi_capture took at the start.
  if (!pending_scan_) return;
  geometry_msgs::Pose ekf_pose;
  const auto how = localization_->scanPose(*pending_scan_, pending_scan_since_, now, &ekf_pose);
  if (how == SlaveLocalization::ScanPose::kWait) return;
  ScanResult out = std::move(*pending_scan_);
  pending_scan_.reset();
  if (how == SlaveLocalization::ScanPose::kEkf) {
    ROS_INFO(
        "slave_agent %s: scan of task %u at (%.3f, %.3f) by the EKF (tf at the scan start: "
        "(%.3f, %.3f))",
        p_->self.c_str(), out.task_id, ekf_pose.position.x, ekf_pose.position.y,
        out.scan_pose.position.x, out.scan_pose.position.y);
    out.scan_pose = ekf_pose;
  }
  if (out.slave.empty()) out.slave = p_->self;
  // The task's owner: with the task id its identity, whoever relays the scan.
  if (out.master.empty())
    out.master = tasks_.count(out.task_id) && !tasks_[out.task_id].master.empty()
                     ? tasks_[out.task_id].master
                     : p_->master;
  std::string err;
  if (!client_->sendScan(masterNow(), out, &err))
    ROS_ERROR("slave_agent %s: sending scan of task %u refused: %s", p_->self.c_str(), out.task_id,
              err.c_str());
  if (relay_master_.empty()) {
    recent_scans_.push_back(out);
    if (recent_scans_.size() > 4) recent_scans_.erase(recent_scans_.begin());
  }
  finishTask(true, "");
}

void SlaveAgent::finishTask(bool success, const std::string& why) {
  stop();
  follower_.clear();
  pending_scan_.reset();
  if (!current_) return;
  const uint32_t id = *current_;
  if (!success) {
    Retry& r = retries_[id];
    ++r.attempts;
    r.failed_at = ros::Time::now();
    r.grid_seq = grid_seq_;
    r.why = why;
    current_.reset();
    state_ = State::IDLE;
    if (r.attempts < p_->max_task_attempts) {
      // Not final: the task stays ours (the peers keep seeing our claim) and is tried again.
      ROS_WARN(
          "slave_agent %s: task %u failed: %s (attempt %d of %d); retrying it after the "
          "other tasks, on a map update or after %.0f s",
          p_->self.c_str(), id, why.c_str(), r.attempts, p_->max_task_attempts, p_->retry_interval);
      detail_ = "task " + std::to_string(id) + " failed (" + why + "), will retry";
      return;
    }
    giveUp(id, why);
    return;
  }
  // The acknowledgement to the master (position ID 1), naming the task and its outcome.
  Position ack;
  ack.header.stamp = ros::Time::now();
  ack.header.frame_id = p_->map_frame;
  ack.pose.x = goal_.x;
  ack.pose.y = goal_.y;
  Task t = tasks_.count(id) ? tasks_[id] : Task();
  t.id = id;
  t.assigned_slave = p_->self;
  t.state = Task::STATE_DONE;
  ack.tasks.push_back(t);
  client_->sendPosition(masterNow(), protocol::PositionId::MASTER_DESTINATION, ack);
  negotiator_->markDone(id, ros::Time::now().toSec());
  ++tasks_done_;
  if (retries_.count(id))
    ROS_INFO("slave_agent %s: task %u done at attempt %d (%u so far)", p_->self.c_str(), id,
             retries_[id].attempts + 1, tasks_done_);
  else
    ROS_INFO("slave_agent %s: task %u done (%u so far)", p_->self.c_str(), id, tasks_done_);
  // The DONE report leaves right behind the scan, not at the next control tick: a slave that
  // dies just after its scan reached the master must not leave the task open for the others.
  flushNegotiator(ros::Time::now().toSec());
  detail_ = "";
  current_.reset();
  state_ = State::IDLE;
}

void SlaveAgent::giveUp(uint32_t id, const std::string& why) {
  const double now = ros::Time::now().toSec();
  const int attempts = retries_.count(id) ? retries_[id].attempts : 0;
  // Hand it to a live peer that has not given it up (it may reach the place from elsewhere or
  // see it on a later map); each slave gives a task up at most once, so this ends.
  if (!given_up_.count(id)) {
    given_up_.insert(id);
    if (const auto h = negotiator_->handBack(id, {}, now)) {
      ROS_WARN("slave_agent %s: giving task %u up after %d failed attempts (%s); handed to %s",
               p_->self.c_str(), id, attempts, why.c_str(), h->to.c_str());
      flushNegotiator(now);
      detail_ = "task " + std::to_string(id) + " handed to " + h->to + " (" + why + ")";
      return;
    }
  }
  // Final: the acknowledgement to the master (position ID 1) says FAILED; the peers hear it
  // as finished (nobody retries it).
  Position ack;
  ack.header.stamp = ros::Time::now();
  ack.header.frame_id = p_->map_frame;
  Task t = tasks_.count(id) ? tasks_[id] : Task();
  ack.pose.x = t.place.x;
  ack.pose.y = t.place.y;
  t.id = id;
  t.assigned_slave = p_->self;
  t.state = Task::STATE_FAILED;
  ack.tasks.push_back(t);
  client_->sendPosition(masterNow(), protocol::PositionId::MASTER_DESTINATION, ack);
  failed_.push_back(id);
  negotiator_->markDone(id, now);
  flushNegotiator(now);
  ROS_ERROR(
      "slave_agent %s: task %u failed for good after %d attempts (%s); no live peer to "
      "take it: reported failed to %s",
      p_->self.c_str(), id, attempts, why.c_str(), masterNow().c_str());
  detail_ = "task " + std::to_string(id) + " failed: " + why;
}

void SlaveAgent::onControl(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  maybeStartCommand(now);
  flushNegotiator(now.toSec());
  ex::Pose2D pose;
  const bool have_pose = currentPose(&pose);
  if (have_pose) negotiator_->setPosition({pose.x, pose.y});

  // 4.3.3: an idle peer gets one of our tasks we are not working on. Checked once a second
  // (each check may cost a distance transform from our position).
  if (have_pose && negotiator_->started() &&
      (now < last_handover_check_ || (now - last_handover_check_).toSec() >= 1.0)) {
    last_handover_check_ = now;
    if (const auto h = negotiator_->handOverToIdle(current_, now.toSec())) {
      const auto it = tasks_.find(h->task);
      ROS_INFO("slave_agent %s: %s is idle; handing it task %u at (%.2f, %.2f)", p_->self.c_str(),
               h->to.c_str(), h->task, it != tasks_.end() ? it->second.place.x : 0.0,
               it != tasks_.end() ? it->second.place.y : 0.0);
      ++handovers_;
    }
  }

  switch (state_) {
    case State::IDLE:
    case State::DONE:
      if (have_pose && negotiator_->started()) startNextTask(pose);
      break;
    case State::NAVIGATING: {
      if (!have_pose) {
        stop();
        break;
      }
      const auto owner = negotiator_->owner(*current_);
      if (!owner || *owner != p_->self) {
        ROS_INFO("slave_agent %s: task %u now belongs to %s", p_->self.c_str(), *current_,
                 owner ? owner->c_str() : "nobody");
        stop();
        follower_.clear();
        current_.reset();
        state_ = State::IDLE;
        break;
      }
      if ((now - task_start_).toSec() > p_->task_timeout) {
        finishTask(false, "navigation timeout");
        break;
      }
      if (now < back_off_until_) {  // stuck at an obstacle: reverse a little, then replan
        geometry_msgs::Twist tw;
        tw.linear.x = -0.1;
        cmd_pub_.publish(tw);
        progress_time_ = now;
        progress_pose_ = pose;
        break;
      }
      if (replan_pending_) {
        replan_pending_ = false;
        planTo(pose, goal_, true);
      }
      const auto cmd = follower_.update(pose, obstacles_, higherPriorityRobots());
      double front = 1e9;
      for (const auto& o : obstacles_)
        if (o.x > 0.0 && std::fabs(o.y) < p_->follower.front_half_width)
          front = std::min(front, o.x);
      ROS_DEBUG_THROTTLE(
          1.0,
          "slave_agent %s: pose (%.2f, %.2f, %.2f) -> v %.2f w %.2f%s (front %.2f m, "
          "%zu higher-priority robots)",
          p_->self.c_str(), pose.x, pose.y, pose.theta, cmd.linear, cmd.angular,
          cmd.blocked ? " blocked" : "", front, higherPriorityRobots().size());
      if (cmd.reached) {
        if (!faced_ && turnToLandmark(pose, now)) break;
        stop();
        if (now >= scan_retry_at_) startScan();
        break;
      }
      // No progress although we command motion (e.g. a wall grazed at the side, outside the
      // front stop box, or a body the laser does not see): reverse, then replan around the
      // robots. Turning on the spot counts as progress; waiting for a robot does not count.
      if (cmd.blocked || std::hypot(pose.x - progress_pose_.x, pose.y - progress_pose_.y) > 0.15 ||
          std::fabs(ex::normalizeAngle(pose.theta - progress_pose_.theta)) > 0.5) {
        progress_time_ = now;
        progress_pose_ = pose;
      } else if ((now - progress_time_).toSec() > p_->stuck_time) {
        ROS_INFO(
            "slave_agent %s: no progress for %.1f s at (%.2f, %.2f); reversing, then "
            "replanning",
            p_->self.c_str(), (now - progress_time_).toSec(), pose.x, pose.y);
        back_off_until_ = now + ros::Duration(p_->back_off_time);
        replan_pending_ = true;
        progress_time_ = now;
        stop();
        break;
      }
      if (cmd.blocked) {
        if (!blocked_) blocked_since_ = now;
        blocked_ = true;
        if ((now - blocked_since_).toSec() > p_->replan_after) {
          // A robot in the way (a higher-priority one we yield to, or one parked on the path)
          // is avoided by replanning around the robots; an obstacle touching the front (a
          // cut corner) needs a short reverse first.
          bool obstacle = false;
          for (const auto& o : obstacles_)
            if (o.x > 0.0 && o.x < p_->follower.obstacle_stop &&
                std::fabs(o.y) < p_->follower.front_half_width)
              obstacle = true;
          ROS_INFO(
              "slave_agent %s: blocked for %.1f s at (%.2f, %.2f) by %s (front %.2f m); "
              "%sreplanning around the robots",
              p_->self.c_str(), (now - blocked_since_).toSec(), pose.x, pose.y,
              obstacle ? "an obstacle" : "a robot", front, obstacle ? "reversing, then " : "");
          if (obstacle) {
            back_off_until_ = now + ros::Duration(p_->back_off_time);
            replan_pending_ = true;
          } else {
            planTo(pose, goal_, true);
          }
          blocked_ = false;
        }
      } else {
        blocked_ = false;
      }
      geometry_msgs::Twist tw;
      tw.linear.x = cmd.linear;
      tw.angular.z = cmd.angular;
      cmd_pub_.publish(tw);
      break;
    }
    case State::SCANNING:
      if (pending_scan_) {  // the result is in; waiting for its EKF pose
        sendPendingScan(now);
        break;
      }
      if ((now - scan_start_).toSec() > p_->scan_timeout) {
        if (scan_attempts_ < 3) {  // the result was lost: scan again from here
          ROS_WARN("slave_agent %s: no RoSi result for task %u after %.0f s; scanning again",
                   p_->self.c_str(), *current_, p_->scan_timeout);
          state_ = State::NAVIGATING;
          scan_retry_at_ = now;
        } else {
          finishTask(false, "scan timeout");
        }
      }
      break;
  }
}

void SlaveAgent::onStatusTimer(const ros::TimerEvent&) { publishStatus(); }

void SlaveAgent::publishStatus() {
  RobotStatus s;
  s.header.stamp = ros::Time::now();
  s.header.frame_id = p_->map_frame;
  s.robot = p_->self;
  s.role = RobotStatus::ROLE_SLAVE;
  switch (state_) {
    case State::IDLE:
      s.state = RobotStatus::STATE_IDLE;
      break;
    case State::NAVIGATING:
      s.state = RobotStatus::STATE_NAVIGATING;
      break;
    case State::SCANNING:
      s.state = RobotStatus::STATE_SCANNING;
      break;
    case State::DONE:
      s.state = RobotStatus::STATE_DONE;
      break;
  }
  ex::Pose2D pose;
  if (currentPose(&pose)) {
    s.pose.x = pose.x;
    s.pose.y = pose.y;
    s.pose.theta = pose.theta;
  }
  s.current_task = current_ ? *current_ : 0;
  s.tasks_done = tasks_done_;
  s.tasks_total = tasks_done_ + static_cast<uint32_t>(negotiator_->openTasks().size());
  s.detail = std::string(stateName(static_cast<int>(state_))) +
             (detail_.empty() ? "" : ": " + detail_) + "; handed over " +
             std::to_string(handovers_) + ", received " + std::to_string(handed_to_me_.size()) +
             ", retries " + std::to_string(retries_started_);
  status_pub_.publish(s);
}

}  // namespace coop_mapping
