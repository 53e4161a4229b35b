// master_explorer node: the ROS wiring of exploration::MasterExplorationLoop (Figs. 4.6 / 4.7).
#include "coop_mapping/ros/exploration_master_explorer.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <std_srvs/Trigger.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/TaskList.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_mapping/ros/exploration_conversions.h"
#include "coop_mapping/ros/log_sink.h"

namespace coop_mapping {
namespace exploration_ros {

namespace ex = coop_mapping::exploration;
using protocol::PositionId;

MasterExplorer::MasterExplorer(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  if (!(ok_ = readMasterExplorerParams(nh_, pnh_, &cfg_))) return;
  robot_ = cfg_.robot;
  loop_ = std::make_unique<ex::MasterExplorationLoop>(cfg_.loop,
                                                      RosLogSink("master_explorer " + robot_));
  poses_ = std::make_unique<RobotPoseSource>(robot_, cfg_.map_frame, cfg_.base_frame,
                                             cfg_.localization == "tf", cfg_.loop.start_pose);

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

  if (cfg_.use_coordinator) {
    client_ = std::make_unique<CoordinatorClient>(nh_, robot_, cfg_.coordinator_ns);
    client_->onPosition([this](const std::string& s, PositionId id, const Position& p) {
      onPeerPosition(s, id, p);
    });
    client_->onEdgeMap([this](const std::string& s, const EdgeMap& m) { onPeerEdgeMap(s, m); });
    client_->onTeamStatus([this](const TeamStatus& s) {
      std::vector<std::pair<std::string, bool>> robots;
      for (const auto& r : s.robots) robots.emplace_back(r.robot, r.up);
      loop_->onTeamStatus(robots, ros::Time::now().toSec());
      flush();
    });
    client_->onScan([this](const std::string& s, const ScanResult& r) {
      ROS_INFO("master_explorer %s: scan result of task %u from %s, republished", robot_.c_str(),
               r.task_id, s.c_str());
      loop_->onScanResult(r.master, r.task_id);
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
      nh_.createTimer(ros::Duration(cfg_.position_period), [this](const ros::TimerEvent&) {
        loop_->onPositionTimer(ros::Time::now().toSec());
        flush();
      });
  edge_timer_ =
      nh_.createTimer(ros::Duration(cfg_.edge_map_period), [this](const ros::TimerEvent&) {
        loop_->onEdgeMapTimer(ros::Time::now().toSec());
        flush();
      });
  task_timer_ = nh_.createTimer(ros::Duration(5.0), [this](const ros::TimerEvent&) {
    loop_->onTaskTimer(ros::Time::now().toSec());
    flush();
  });
  const auto& lp = cfg_.loop;
  ROS_INFO(
      "master_explorer %s: strategy %s, selection %s, grid %dx%d @ %.2f m, localization %s, peers "
      "%zu, slaves %zu",
      robot_.c_str(), lp.strategy.name.c_str(),
      ex::selectionMethodName(lp.strategy.prospect.method), lp.grid.width, lp.grid.height,
      lp.grid.resolution, cfg_.localization.c_str(), lp.peers.size(), lp.slaves.size());
}

MasterExplorer::~MasterExplorer() = default;

// ---------------------------------------------------------------------------------------- inputs
void MasterExplorer::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& p = msg->pose.pose;
  const ex::Pose2D pose{p.position.x, p.position.y,
                        std::isfinite(p.orientation.w) ? tf2::getYaw(p.orientation) : NAN};
  loop_->onOdometry(pose, msg->header.stamp.toSec(), ros::Time::now().toSec());
  if (std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta))
    poses_->setOdom(pose);
}

void MasterExplorer::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  // As octomap_server does with a tf MessageFilter: a scan is inserted only once the sensor
  // pose at its stamp is known (the pose of the 360 deg sweep changes by ~5 deg per 0.1 s).
  if (!poses_->canTransform(msg->header.frame_id, msg->header.stamp)) {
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
    if (poses_->canTransform(m->header.frame_id, m->header.stamp)) {
      processScan(m);
    } else if ((now - m->header.stamp).toSec() < 1.0) {
      break;  // wait for its transform
    } else {
      ROS_WARN_THROTTLE(10.0,
                        "master_explorer %s: no %s -> %s at a scan's stamp after 1 s: scan dropped",
                        robot_.c_str(), cfg_.map_frame.c_str(), m->header.frame_id.c_str());
    }
    pending_scans_.pop_front();
  }
}

void MasterExplorer::processScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::string err;
  const auto scan = fromLaserScan(*msg, cfg_.loop.max_insert_range, &err);
  if (!scan) {
    ROS_WARN_THROTTLE(5.0, "master_explorer %s: scan rejected: %s", robot_.c_str(), err.c_str());
    return;
  }
  ex::Pose2D lp;
  if (!poses_->laserPose(msg->header.stamp, msg->header.frame_id, &lp)) return;
  loop_->onScan(lp, *scan, poses_->pose(), ros::Time::now().toSec());
}

void MasterExplorer::onFeatureMap(const FeatureMap::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != cfg_.map_frame) {
    ROS_WARN_THROTTLE(10.0, "master_explorer %s: feature map in frame '%s', expected '%s': ignored",
                      robot_.c_str(), msg->header.frame_id.c_str(), cfg_.map_frame.c_str());
    return;
  }
  feature_map_ = *msg;
  loop_->onLandmarks(toLandmarks(*msg), ros::Time::now().toSec());
  flush();
}

void MasterExplorer::onPeerPosition(const std::string& source, PositionId id, const Position& p) {
  const double now = ros::Time::now().toSec();
  if (loop_->isSlave(source)) {
    if (id == PositionId::ACTUAL) loop_->onSlavePosition(source, ex::Point2D{p.pose.x, p.pose.y});
    if (id == PositionId::MASTER_DESTINATION) loop_->onSlaveReport(source, fromTaskMsgs(p.tasks));
  } else if (id == PositionId::SCANNING) {  // the peer master's planned scan places
    loop_->onPeerScanPlaces(source, fromTaskMsgs(p.tasks));
  } else if (id == PositionId::ACTUAL) {
    loop_->onPeerPose(source, ex::Pose2D{p.pose.x, p.pose.y, p.pose.theta}, now);
  } else if (id == PositionId::MASTER_DESTINATION) {
    std::vector<std::string> dropped;
    const ex::Acknowledgement ack = fromAcknowledgementMsg(p, &dropped);
    for (const auto& why : dropped)
      ROS_WARN_THROTTLE(5.0, "master_explorer %s: acknowledgement of %s: %s: event dropped",
                        robot_.c_str(), source.c_str(), why.c_str());
    loop_->onPeerAcknowledgement(source, ack, now);
  }
  flush();
}

void MasterExplorer::onPeerEdgeMap(const std::string& source, const EdgeMap& m) {
  if (!loop_->isPeer(source)) return;
  std::string err;
  const auto d = fromEdgeMapMsg(m, &err);
  if (!d) {
    ROS_WARN("master_explorer %s: edge map from %s rejected: %s", robot_.c_str(), source.c_str(),
             err.c_str());
    return;
  }
  loop_->onPeerEdgeMap(source, *d);
}

void MasterExplorer::onControl(const ros::TimerEvent&) {
  processPendingScans();
  loop_->tick(ros::Time::now().toSec(), poses_->pose());
  flush();
}

// --------------------------------------------------------------------------------------- outputs
void MasterExplorer::flush() {
  ex::MasterOutbox o = loop_->takeOutbox();
  if (o.new_plan)
    frontier_pub_.publish(
        toFrontierMarkers(loop_->lastPlan(), loop_->grid(), cfg_.map_frame, ros::Time::now()));
  if (o.path) plan_pub_.publish(toPathMsg(*o.path, cfg_.map_frame, ros::Time::now()));
  for (const auto& c : o.state_changes) {
    // observers see every state change (not only the 1 Hz status), and the grid it is done with
    if (c.to == ex::MasterState::DONE) {
      publishGrid();
      count_wall_ = ros::WallTime();
    }
    publishStatus();
  }
  for (int i = 0; i < o.stereo_captures; ++i)
    if (capture_client_.exists()) {
      std_srvs::Trigger srv;
      capture_client_.call(srv);
    }
  if (o.cmd) {
    geometry_msgs::Twist t;
    t.linear.x = o.cmd->linear;
    t.angular.z = o.cmd->angular;
    cmd_pub_.publish(t);
  }
  sendMessages(o);
  if (o.task_list) sendTaskLists(*o.task_list);
}

void MasterExplorer::sendMessages(ex::MasterOutbox& o) {
  if (!client_) return;
  std::string err;
  for (const auto& a : o.acks) {
    const Position p = toAcknowledgementMsg(a.first, cfg_.map_frame);
    for (const auto& peer : a.second)
      if (!client_->sendPosition(peer, PositionId::MASTER_DESTINATION, p, &err))
        ROS_WARN_THROTTLE(5.0, "master_explorer %s: acknowledgement to %s refused: %s",
                          robot_.c_str(), peer.c_str(), err.c_str());
  }
  for (const auto& e : o.edge_maps) {
    EdgeMap m = toEdgeMapMsg(e.first);
    m.header.stamp = ros::Time::now();
    m.header.frame_id = cfg_.map_frame;
    m.resolution = loop_->grid().resolution();
    Position scan_pos;
    scan_pos.header = m.header;
    scan_pos.pose = m.scan_pose;
    for (const auto& peer : e.second)
      if (!client_->sendEdgeMap(peer, m, &err) ||
          !client_->sendPosition(peer, PositionId::SCANNING, scan_pos, &err))
        ROS_WARN_THROTTLE(5.0, "master_explorer %s: edge map to %s refused: %s", robot_.c_str(),
                          peer.c_str(), err.c_str());
  }
  Position p;
  p.header.stamp = ros::Time::now();
  p.header.frame_id = cfg_.map_frame;
  if (o.actual_position) {
    const ex::Pose2D& me = o.actual_position->first;
    p.pose.x = me.x, p.pose.y = me.y, p.pose.theta = me.theta;
    for (const auto& peer : o.actual_position->second)
      client_->sendPosition(peer, PositionId::ACTUAL, p, nullptr);
  }
  if (o.scan_places) {  // ID 3 with our planned tasks (master_scan_planning.h)
    const Position s = toScanPlacesMsg(o.scan_places->first, o.scan_places->second, p.header.stamp);
    for (const auto& peer : o.scan_places_to)
      client_->sendPosition(peer, PositionId::SCANNING, s, nullptr);
  }
}

void MasterExplorer::sendTaskLists(const ex::TaskListOut& out) {
  const TaskList list =
      toTaskListMsg(out, robot_, cfg_.slave_strategy, cfg_.map_frame, ros::Time::now());
  task_pub_.publish(list);
  if (!client_) return;
  nav_msgs::OccupancyGrid og;
  toGridMsg(loop_->grid(), &og);
  og.header = list.header;
  FeatureMap fb = feature_map_;
  fb.header.frame_id = cfg_.map_frame;
  for (const auto& c : out.commands) {
    // Command packet (Fig. 5.3): destination of the slave (ID 2) with the task list, FB, OG.
    const Position cmd = toCommandMsg(c, out.master_position, list.header);
    std::string err;
    if (!client_->sendPosition(c.slave, PositionId::SLAVE_DESTINATION, cmd, &err) ||
        !client_->sendFeatureMap(c.slave, fb, &err) || !client_->sendGrid(c.slave, og, &err)) {
      ROS_WARN_THROTTLE(10.0, "master_explorer %s: command packet to %s refused: %s",
                        robot_.c_str(), c.slave.c_str(), err.c_str());
      loop_->markTasksDirty();  // try again later
    }
  }
}

// -------------------------------------------------------------------------------- publishing
void MasterExplorer::publishStatus() {
  // explored fraction: two passes over the grid, recounted at most every grid_wall_period wall s
  const auto& grid = loop_->grid();
  if (count_wall_.isZero() ||
      (ros::WallTime::now() - count_wall_).toSec() >= cfg_.grid_wall_period) {
    count_wall_ = ros::WallTime::now();
    open_cells_ = grid.count(ex::CellClass::OPEN);
    unknown_cells_ = grid.count(ex::CellClass::UNKNOWN);
  }
  RobotStatus s = toMasterStatus(*loop_, robot_, poses_->pose(), open_cells_, unknown_cells_,
                                 cfg_.loop.strategy.area);
  s.header.stamp = ros::Time::now();
  s.header.frame_id = cfg_.map_frame;
  status_pub_.publish(s);
}

void MasterExplorer::publishGrid() {
  last_grid_wall_ = ros::WallTime::now();
  nav_msgs::OccupancyGrid g;
  toGridMsg(loop_->grid(), &g);
  g.header.stamp = ros::Time::now();
  g.header.frame_id = cfg_.map_frame;
  grid_pub_.publish(g);
}

void MasterExplorer::onPublish(const ros::TimerEvent&) {
  // 1 Hz sim, but at most every grid_wall_period wall s (each message is ~0.4 MB for every
  // subscriber); a master that is done publishes its final grid at once (flush()).
  if (last_grid_wall_.isZero() ||
      (ros::WallTime::now() - last_grid_wall_).toSec() >= cfg_.grid_wall_period)
    publishGrid();
  publishStatus();
  if (!client_) {
    loop_->sendTasksIfDirty(ros::Time::now().toSec());
    flush();
  }
}

}  // namespace exploration_ros
}  // namespace coop_mapping
