// slave_agent: ROS wiring around allocation::SlaveTaskExecutor (see slave_agent.h).
#include "coop_mapping/ros/slave_agent.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Path.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>

#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/StartScan.h"
#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/allocation_conversions.h"
#include "coop_mapping/ros/coordinator_conversions.h"
#include "coop_mapping/ros/exploration_conversions.h"

namespace coop_mapping {
namespace a = allocation;
namespace ex = exploration;

struct SlaveAgent::Params {
  std::string coordinator_ns = "team1";  ///< the responder's name (a global namespace)
  std::string map_frame = "map";
  SlaveLocalization::Params loc;  ///< frames, initial pose, EKF frame poses
  double control_rate = 10.0, status_rate = 2.0;
  a::ExecutorParams ex;  ///< self, master, team, timeouts, navigation and negotiation
};

namespace {

const char* const kSlave = "slave_agent";

}  // namespace

SlaveAgent::SlaveAgent(ros::NodeHandle nh, ros::NodeHandle pnh)
    : p_(std::make_unique<Params>()), nh_(nh) {
  if (!readParameters(pnh)) {
    ros::requestShutdown();
    return;
  }
  const std::string& self = p_->ex.self;
  executor_ = std::make_unique<a::SlaveTaskExecutor>(p_->ex);
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  localization_ = std::make_unique<SlaveLocalization>(nh_, p_->loc, tf_buffer_.get());

  client_ = std::make_unique<CoordinatorClient>(nh_, self, p_->coordinator_ns);
  client_->onPosition([this](const std::string& s, protocol::PositionId id, const Position& p) {
    onPosition(s, id, p);
  });
  client_->onGrid([this](const std::string& s, const nav_msgs::OccupancyGrid& g) { onGrid(s, g); });
  client_->onFeatureMap([this](const std::string& s, const FeatureMap& m) {
    // The FB map is for the EKF in localization mode: forwarded to ekf_slam.
    if (s != p_->ex.master) {
      ROS_WARN("%s %s: feature map from %s (not my master) ignored", kSlave, p_->ex.self.c_str(),
               s.c_str());
      return;
    }
    localization_->onFeatureMap(s, m);
  });
  client_->onTeamStatus([this](const TeamStatus& s) { onTeamStatus(s); });
  client_->onDeliveryFailed([this](const std::string& d, uint64_t seq, const std::string& why) {
    ROS_WARN("%s %s: message %llu to %s failed: %s", kSlave, p_->ex.self.c_str(),
             static_cast<unsigned long long>(seq), d.c_str(), why.c_str());
  });

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  status_pub_ = nh_.advertise<RobotStatus>("status", 10, true);
  plan_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
  laser_sub_ = nh_.subscribe("scan", 5, &SlaveAgent::onLaser, this);
  scan_done_sub_ = nh_.subscribe("rosi/scan_done", 5, &SlaveAgent::onScanDone, this);
  scan_status_sub_ = nh_.subscribe("rosi/scan_status", 5, &SlaveAgent::onScanStatus, this);
  scan_client_ = nh_.serviceClient<StartScan>("rosi/scan");
  control_timer_ =
      nh_.createTimer(ros::Duration(1.0 / p_->control_rate), &SlaveAgent::onControl, this);
  status_timer_ =
      nh_.createTimer(ros::Duration(1.0 / p_->status_rate), &SlaveAgent::onStatusTimer, this);
  position_timer_ =
      nh_.createTimer(ros::Duration(p_->ex.position_period), &SlaveAgent::onPositionTimer, this);
  ok_ = true;
  ROS_INFO("%s %s: master %s, team [%zu slaves], coordinator %s", kSlave, self.c_str(),
           p_->ex.master.c_str(), p_->ex.team.size(), p_->coordinator_ns.c_str());
}

SlaveAgent::~SlaveAgent() = default;

bool SlaveAgent::readParameters(ros::NodeHandle& pnh) {
  Params& p = *p_;
  a::ExecutorParams& e = p.ex;
  e = a::slaveAgentDefaults();
  a::NegotiationParams& n = e.negotiation;
  // nh_'s namespace, not ros::this_node's: as a nodelet the process is the manager.
  const std::string ns = robotNameFromNamespace(nh_.getNamespace());
  pnh.param<std::string>("robot_name", e.self, ns.empty() ? "slave1" : ns);
  pnh.param<std::string>("coordinator_ns", p.coordinator_ns, p.coordinator_ns);
  pnh.param<std::string>("master", e.master, e.master);
  pnh.param("team", e.team, std::vector<std::string>{});
  pnh.param("masters", e.masters, std::vector<std::string>{"master1", "master2"});
  pnh.param<std::string>("distributed_variant", e.variant_name, e.variant_name);
  pnh.param<std::string>("map_frame", p.map_frame, p.map_frame);
  pnh.param<std::string>("base_frame", p.loc.base_frame, prefixedFrame(e.self, "base_link"));
  pnh.param<std::string>("frame_pose_topic", p.loc.frame_pose_topic, p.loc.frame_pose_topic);
  std::vector<double> init;
  pnh.param("initial_pose", init, std::vector<double>{0.0, 0.0, 0.0});
  const auto get = [&pnh](const char* k, double* v) { pnh.param(k, *v, *v); };
  a::readExecutorParams(get, &e);
  get("control_rate", &p.control_rate);
  get("status_rate", &p.status_rate);
  get("scan_pose_wait", &p.loc.scan_pose_wait);
  pnh.param("unknown_traversable", e.traversability.unknown_traversable, false);
  pnh.param("face_landmark", e.face_landmark, e.face_landmark);
  pnh.param("face_task_heading", e.face_task_heading, e.face_task_heading);
  pnh.param("idle_handover", n.idle_handover, n.idle_handover);
  pnh.param("max_task_attempts", e.max_task_attempts, e.max_task_attempts);

  std::optional<std::string> err = a::checkParams(e);
  if (init.size() != 3 || !std::isfinite(init[0] + init[1] + init[2]))
    err = "~initial_pose must be [x, y, theta] (finite)";
  else if (!(p.control_rate > 0) || !(p.status_rate > 0))
    err = "~control_rate, ~status_rate and ~position_period must be > 0";
  else if (!(p.loc.scan_pose_wait >= 0))
    err = "~scan_pose_wait must be >= 0 (s)";
  if (err) {
    ROS_FATAL("%s %s: %s", kSlave, e.self.c_str(), err->c_str());
    return false;
  }
  p.loc.self = e.self;
  p.loc.map_frame = p.map_frame;
  p.loc.initial_x = init[0];
  p.loc.initial_y = init[1];
  p.loc.initial_theta = init[2];
  if (std::find(e.team.begin(), e.team.end(), e.self) == e.team.end()) {
    if (!e.team.empty())
      ROS_WARN("%s %s: ~team does not list this slave; adding it", kSlave, e.self.c_str());
    e.team.push_back(e.self);
  }
  n.strategy = *a::parseStrategy(e.variant_name);
  return true;
}

void SlaveAgent::onLaser(const sensor_msgs::LaserScan::ConstPtr& msg) {
  if (!laser_offset_known_) {
    try {
      const auto t =
          tf_buffer_->lookupTransform(p_->loc.base_frame, msg->header.frame_id, ros::Time(0));
      laser_offset_x_ = t.transform.translation.x;
      laser_offset_known_ = true;
    } catch (const tf2::TransformException&) {
      laser_offset_x_ = 0.0;  // until the robot description is up
    }
  }
  obstacles_ = laserObstacles(*msg, laser_offset_x_);
}

// ---- Coordinator: command packet, grid, negotiation, liveness
void SlaveAgent::onPosition(const std::string& source, protocol::PositionId id, const Position& p) {
  const double now = ros::Time::now().toSec();
  const auto& team = p_->ex.team;
  if (id == protocol::PositionId::ACTUAL) {
    executor_->robotPosition(source, {p.pose.x, p.pose.y}, now);
  } else if (source == p_->ex.master && id == protocol::PositionId::SLAVE_DESTINATION) {
    // The command (Fig. 5.3): the task list; the FB and OG maps follow.
    std::vector<a::ExecTask> list;
    for (const Task& t : p.tasks) {
      list.push_back(toExecTask(t));
      if (std::isfinite(t.place.x) && std::isfinite(t.place.y)) tasks_[t.id] = t;
    }
    executor_->command(source, list, now);
  } else if (std::find(team.begin(), team.end(), source) != team.end()) {
    std::string err;
    const auto m = fromPosition(source, p_->ex.self, id, p, &err);
    if (m)
      executor_->negotiation(*m, now);
    else
      ROS_WARN("%s %s: bad message from %s: %s", kSlave, p_->ex.self.c_str(), source.c_str(),
               err.c_str());
  } else {
    ROS_WARN("%s %s: unexpected position id %d from %s ignored", kSlave, p_->ex.self.c_str(),
             static_cast<int>(id), source.c_str());
  }
  drain();
}

void SlaveAgent::onGrid(const std::string& source, const nav_msgs::OccupancyGrid& g) {
  if (source != p_->ex.master) {
    ROS_WARN("%s %s: grid from %s (not my master) ignored", kSlave, p_->ex.self.c_str(),
             source.c_str());
    return;
  }
  // The coordinator's message check (sizes, finite origin) and the exploration conversion.
  std::string err;
  auto grid = checkMessage(g) ? std::nullopt : exploration_ros::fromGridMsg(g, &err);
  if (!grid) {
    const auto why = checkMessage(g);
    ROS_WARN("%s %s: grid from %s (%ux%u, %zu cells) ignored: %s", kSlave, p_->ex.self.c_str(),
             source.c_str(), g.info.width, g.info.height, g.data.size(),
             why ? why->c_str() : err.c_str());
    return;
  }
  const ex::GridParams gp = grid->params();
  executor_->setGrid(std::move(*grid));
  ROS_INFO("%s %s: grid %dx%d at %.2f m from %s", kSlave, p_->ex.self.c_str(), gp.width, gp.height,
           gp.resolution, source.c_str());
}

void SlaveAgent::onTeamStatus(const TeamStatus& status) {
  std::vector<a::Liveness> robots;
  for (const auto& r : status.robots) robots.push_back({r.robot, static_cast<bool>(r.up)});
  executor_->teamStatus(robots, ros::Time::now().toSec(), ros::WallTime::now().toSec());
  drain();
}

void SlaveAgent::onPositionTimer(const ros::TimerEvent&) {
  const auto pose = localization_->pose();
  if (!pose || !std::isfinite(pose->x + pose->y + pose->theta)) return;
  executor_->setPosition(*pose);
  Position p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = p_->map_frame;
  p.pose.x = pose->x;
  p.pose.y = pose->y;
  p.pose.theta = pose->theta;
  for (const auto& r : executor_->positionRecipients())
    client_->sendPosition(r, protocol::PositionId::ACTUAL, p);
}

// ---- Control step and the executor's outputs
void SlaveAgent::onControl(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  const bool scanning = executor_->state() == a::ExecState::SCANNING;
  executor_->setLandmarks(localization_->landmarks());
  executor_->tick(now.toSec(), localization_->pose(), obstacles_);
  drain();
  if (scanning) sendPendingScan(now);  // the result waits for its EKF pose
}

void SlaveAgent::drain() {
  for (a::ExecOutbox o = executor_->takeOutbox(); !o.empty(); o = executor_->takeOutbox()) {
    for (const auto& l : o.logs) {
      using L = ros::console::levels::Level;
      static const L kLevel[] = {L::Debug, L::Info, L::Warn, L::Error};  // ExecLog::Level order
      ROS_LOG(kLevel[static_cast<int>(l.level)], ROSCONSOLE_DEFAULT_NAME, "%s", l.text.c_str());
    }
    for (const auto& c : o.cmds) {
      geometry_msgs::Twist tw;
      tw.linear.x = c.linear;
      tw.angular.z = c.angular;
      cmd_pub_.publish(tw);
    }
    for (const auto& path : o.plans)
      plan_pub_.publish(exploration_ros::toPathMsg(path, p_->map_frame, ros::Time::now()));
    for (const auto& ack : o.acks) {
      // The acknowledgement to the master (position ID 1), naming the task and its outcome.
      const auto t = tasks_.find(ack.task);
      client_->sendPosition(ack.to, protocol::PositionId::MASTER_DESTINATION,
                            toAckPosition(ack, t != tasks_.end() ? t->second : Task(), p_->ex.self,
                                          p_->map_frame, ros::Time::now()));
    }
    for (const auto& m : o.messages) {
      protocol::PositionId id;
      const Position pos = toPosition(m, &id);
      std::string err;
      if (!client_->sendPosition(m.to, id, pos, &err))
        ROS_WARN_THROTTLE(5.0, "%s %s: send to %s refused: %s", kSlave, p_->ex.self.c_str(),
                          m.to.c_str(), err.c_str());
    }
    if (o.relay) relayTo(*o.relay);
    for (const auto& r : o.scans) requestScan(r);
  }
}

void SlaveAgent::requestScan(const a::ScanRequest& r) {
  StartScan srv;
  srv.request.task_id = r.task;
  srv.request.duration = r.duration;
  const bool accepted = scan_client_.exists() && scan_client_.call(srv) && srv.response.accepted;
  executor_->scanRequestResult(ros::Time::now().toSec(), accepted, srv.response.scan_id,
                               srv.response.message);
}

void SlaveAgent::relayTo(const std::string& survivor) {
  ROS_WARN("%s %s: master %s is down; results go to %s now (%zu recent scans again)", kSlave,
           p_->ex.self.c_str(), p_->ex.master.c_str(), survivor.c_str(), recent_scans_.size());
  for (const auto& sc : recent_scans_) {
    std::string err;
    if (!client_->sendScan(survivor, sc, &err))
      ROS_ERROR("%s %s: sending scan of task %u to %s refused: %s", kSlave, p_->ex.self.c_str(),
                sc.task_id, survivor.c_str(), err.c_str());
  }
}

// ---- RoSi results
void SlaveAgent::onScanStatus(const RosiScanStatus::ConstPtr& msg) {
  executor_->scanStatus(ros::Time::now().toSec(), msg->task_id, msg->scan_id, msg->complete,
                        msg->message);
  drain();
}

void SlaveAgent::onScanDone(const ScanResult::ConstPtr& msg) {
  const ros::Time now = ros::Time::now();
  if (!executor_->scanResult(msg->task_id, now.toSec())) {
    drain();
    return;
  }
  localization_->holdScan(*msg, now);
  sendPendingScan(now);
}

void SlaveAgent::sendPendingScan(const ros::Time& now) {
  // The scanning pose is the EKF pose corrected by this scan's own RoSi features (ekf_slam's
  // frame pose at the scan stamp); without an EKF, the tf pose rosi_capture took at the start.
  if (!localization_->holdingScan()) return;
  if (!executor_->awaitingScanSend()) {  // the attempt ended meanwhile
    localization_->dropScan();
    return;
  }
  auto out = localization_->readyScan(now);
  if (!out) return;
  if (out->slave.empty()) out->slave = p_->ex.self;
  // The task's owner: with the task id its identity, whoever relays the scan.
  if (out->master.empty()) out->master = executor_->taskMaster(out->task_id);
  std::string err;
  const std::string to = executor_->masterNow();
  if (!client_->sendScan(to, *out, &err))
    ROS_ERROR("%s %s: sending scan of task %u refused: %s", kSlave, p_->ex.self.c_str(),
              out->task_id, err.c_str());
  if (to == p_->ex.master) {
    recent_scans_.push_back(*out);
    if (recent_scans_.size() > 4) recent_scans_.erase(recent_scans_.begin());
  }
  executor_->scanSent(now.toSec());
  drain();
}

void SlaveAgent::onStatusTimer(const ros::TimerEvent&) {
  RobotStatus s = toStatusMsg(executor_->status(), p_->ex.self);
  s.header.stamp = ros::Time::now();
  s.header.frame_id = p_->map_frame;
  if (const auto pose = localization_->pose();
      pose && std::isfinite(pose->x + pose->y + pose->theta)) {
    s.pose.x = pose->x;
    s.pose.y = pose->y;
    s.pose.theta = pose->theta;
  }
  status_pub_.publish(s);
}

}  // namespace coop_mapping
