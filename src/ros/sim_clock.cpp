#include "coop_mapping/ros/sim_clock.h"

#include <nodelet/NodeletList.h>
#include <ros/service.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace coop_mapping {
namespace sim_ros {

SimClock::SimClock(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  double rtf, step, start, duration;
  pnh.param("real_time_factor", rtf, 20.0);
  pnh.param("step", step, 0.01);
  pnh.param("start_time", start, 1.0);
  pnh.param("duration", duration, 0.0);
  double wait_timeout = 60.0;
  pnh.param("wait_for_subscribers", wait_subscribers_, 0);
  pnh.param("wait_timeout", wait_timeout, wait_timeout);
  // As nodelets (two_masters.launch nodelets:=true) the team's nodes share one manager process,
  // i.e. one /clock subscriber that appears before its nodelets are loaded: also wait until the
  // manager lists ~wait_nodelets loaded nodelets.
  pnh.param<std::string>("wait_nodelet_manager", wait_manager_, "");
  pnh.param("wait_nodelets", wait_nodelets_, 0);
  if (!(rtf > 0.0 && rtf <= 10000.0) || !(step > 0.0 && step <= 1.0) || !(start >= 0.0)) {
    ROS_FATAL(
        "sim_clock: need 0 < ~real_time_factor <= 10000, 0 < ~step <= 1, ~start_time >= 0 "
        "(got %g, %g, %g)",
        rtf, step, start);
    return;
  }
  // /clock is a global topic by ROS convention: resolve it from the root namespace.
  ros::NodeHandle root("/");
  pub_ = root.advertise<rosgraph_msgs::Clock>("clock", 10);
  now_ = ros::Time(start);
  step_ = ros::Duration(step);
  end_ = duration > 0.0 ? now_ + ros::Duration(duration) : ros::Time();
  // A large launch (the two-master scenario: ~25 nodes) takes many wall seconds to start on a
  // loaded machine; at 10-30 x real time the first nodes would have run minutes of sim time
  // before the last (map_fusion, the monitor) subscribe. Hold the clock at start_time until
  // every node of the run subscribes to /clock (each node with use_sim_time does).
  wait_until_ = ros::WallTime::now() + ros::WallDuration(std::max(0.0, wait_timeout));
  // Lock-step (adaptive real-time factor): heartbeat topics of the nodes that must keep up.
  std::vector<std::string> topics;
  double max_lag = 0.45;
  pnh.param("heartbeat_topics", topics, topics);
  pnh.param("max_lag", max_lag, max_lag);
  pnh.param("heartbeat_timeout", heartbeat_timeout_, heartbeat_timeout_);
  if (!(max_lag > 0.0) || !(heartbeat_timeout_ > 0.0)) {
    ROS_FATAL("sim_clock: need ~max_lag > 0 and ~heartbeat_timeout > 0 (got %g, %g)", max_lag,
              heartbeat_timeout_);
    return;
  }
  for (const auto& entry : topics) {
    // "topic" or "topic:max_lag" (a ROS name has no ':'); the lag must exceed the topic's
    // period plus one step, else the held clock would wait for a message that only a later
    // time brings (until ~heartbeat_timeout).
    Heartbeat h;
    h.topic = entry;
    h.max_lag = max_lag;
    const auto colon = entry.rfind(':');
    if (colon != std::string::npos) {
      h.topic = entry.substr(0, colon);
      char* end = nullptr;
      const std::string num = entry.substr(colon + 1);
      h.max_lag = std::strtod(num.c_str(), &end);
      if (num.empty() || *end != '\0' || !(h.max_lag > 0.0)) {
        ROS_ERROR(
            "sim_clock: heartbeat '%s' is not 'topic' or 'topic:max_lag' with max_lag > 0: ignored",
            entry.c_str());
        continue;
      }
    }
    if (h.topic.empty()) continue;
    heartbeats_.push_back(h);
  }
  for (size_t i = 0; i < heartbeats_.size(); ++i)
    heartbeat_subs_.push_back(root.subscribe<topic_tools::ShapeShifter>(
        heartbeats_[i].topic, 1,
        [this, i](const topic_tools::ShapeShifter::ConstPtr& m) { onHeartbeat(i, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  started_ = wait_subscribers_ <= 0;
  period_ = ros::WallDuration(step / rtf);
  if (started_)
    timer_ = nh.createWallTimer(period_, &SimClock::onTick, this);
  else  // a slow check while waiting: ticking at 1500 Hz would load the machine that starts up
    wait_timer_ = nh.createWallTimer(ros::WallDuration(0.1), &SimClock::onWait, this);
  ROS_INFO(
      "sim_clock: %g x real time%s, step %g s, from t = %g s%s", rtf,
      heartbeats_.empty()
          ? ""
          : (" at most, lock-step on " + std::to_string(heartbeats_.size()) + " heartbeats")
                .c_str(),
      step, start,
      started_ ? "" : (", once " + std::to_string(wait_subscribers_) + " nodes subscribe").c_str());
  ok_ = true;
}

void SimClock::onTick(const ros::WallTimerEvent&) {
  if (!end_.isZero() && now_ >= end_) {
    timer_.stop();
    ROS_INFO("sim_clock: reached the end time %.3f s", end_.toSec());
    return;
  }
  const ros::WallTime wall = ros::WallTime::now();
  if (!heartbeats_.empty() && lagging(wall)) {
    held_wall_ += period_.toSec();
    return;  // hold: the lagging node catches up first (same time, no message)
  }
  ++ticks_;
  rosgraph_msgs::Clock c;
  c.clock = now_;
  pub_.publish(c);
  now_ += step_;
}

void SimClock::onHeartbeat(size_t i, const topic_tools::ShapeShifter::ConstPtr&) {
  if (i >= heartbeats_.size()) return;
  // Any message type (cmd_vel has no header): the heartbeat is the clock value current when
  // the message arrives here, i.e. the node published it at most one step before.
  Heartbeat& h = heartbeats_[i];
  h.stamp = now_;
  h.received = ros::WallTime::now();
}

bool SimClock::lagging(const ros::WallTime& wall) {
  Heartbeat* worst = nullptr;
  double worst_lag = 0.0;
  for (auto& h : heartbeats_) {
    // Not heard yet, or silent for heartbeat_timeout wall s (a dead or stopped node, a run
    // that kills a robot): it does not hold the clock. Wall-clock liveness stays wall-clock.
    if (h.received.isZero() || (wall - h.received).toSec() > heartbeat_timeout_) continue;
    const double lag = (now_ - h.stamp).toSec();
    if (lag > h.max_lag && lag - h.max_lag > worst_lag) {
      worst_lag = lag - h.max_lag;
      worst = &h;
    }
  }
  if (last_hold_log_.isZero()) last_hold_log_ = wall;
  const double since = (wall - last_hold_log_).toSec();
  if (since >= 30.0) {
    if (held_wall_ > 0.0) {
      size_t most = 0;
      for (size_t i = 1; i < heartbeats_.size(); ++i)
        if (heartbeats_[i].holds > heartbeats_[most].holds) most = i;
      ROS_INFO(
          "sim_clock: held %.0f %% of the last %.0f wall s for lagging nodes, most for %s (%.1f x "
          "real time)",
          100.0 * held_wall_ / since, since, heartbeats_[most].topic.c_str(),
          ticks_ * step_.toSec() / since);
    }
    for (auto& h : heartbeats_) h.holds = 0;
    held_wall_ = 0.0;
    ticks_ = 0;
    last_hold_log_ = wall;
  }
  if (worst) ++worst->holds;
  if (worst)
    ROS_DEBUG_THROTTLE(5.0, "sim_clock: holding at %.2f s: %s lags %.2f s", now_.toSec(),
                       worst->topic.c_str(), (now_ - worst->stamp).toSec());
  return worst != nullptr;
}

void SimClock::onWait(const ros::WallTimerEvent&) {
  if (started_) return;
  rosgraph_msgs::Clock c;
  c.clock = now_;
  const int n = static_cast<int>(pub_.getNumSubscribers());
  const bool wait_nodelets = wait_nodelets_ > 0 && !wait_manager_.empty();
  const bool nodelets_missing = wait_nodelets && nodeletsLoaded() < wait_nodelets_;
  if ((n < wait_subscribers_ || nodelets_missing) && ros::WallTime::now() <= wait_until_) {
    pub_.publish(c);  // valid but standing time: nodes initialise, their timers do not fire yet
    return;
  }
  started_ = true;
  wait_timer_.stop();
  const std::string nodelets = wait_nodelets ? " and " + std::to_string(loaded_nodelets_) + " of " +
                                                   std::to_string(wait_nodelets_) +
                                                   " nodelets in " + wait_manager_
                                             : std::string();
  if (n >= wait_subscribers_ && !nodelets_missing)
    ROS_INFO("sim_clock: %d subscribers%s, starting the clock", n, nodelets.c_str());
  else
    ROS_WARN(
        "sim_clock: only %d of %d expected subscribers%s after ~wait_timeout; starting the "
        "clock anyway",
        n, wait_subscribers_, nodelets.c_str());
  timer_ = nh_.createWallTimer(period_, &SimClock::onTick, this);
}

int SimClock::nodeletsLoaded() {
  const ros::WallTime now = ros::WallTime::now();
  if (now < next_list_) return loaded_nodelets_;
  next_list_ = now + ros::WallDuration(0.5);
  const std::string service = wait_manager_ + "/list";
  nodelet::NodeletList list;
  // exists() first: call() on a service not yet advertised would log an error each time.
  if (ros::service::exists(service, false) && ros::service::call(service, list))
    loaded_nodelets_ = static_cast<int>(list.response.nodelets.size());
  return loaded_nodelets_;
}

}  // namespace sim_ros
}  // namespace coop_mapping
