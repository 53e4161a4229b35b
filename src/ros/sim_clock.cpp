#include "coop_mapping/ros/sim_clock.h"

#include <rosgraph_msgs/Clock.h>

#include <algorithm>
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
  if (!(rtf > 0.0 && rtf <= 10000.0) || !(step > 0.0 && step <= 1.0) || !(start >= 0.0)) {
    ROS_FATAL("sim_clock: need 0 < ~real_time_factor <= 10000, 0 < ~step <= 1, ~start_time >= 0 "
              "(got %g, %g, %g)", rtf, step, start);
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
  started_ = wait_subscribers_ <= 0;
  period_ = ros::WallDuration(step / rtf);
  if (started_)
    timer_ = nh.createWallTimer(period_, &SimClock::onTick, this);
  else  // a slow check while waiting: ticking at 1500 Hz would load the machine that starts up
    wait_timer_ = nh.createWallTimer(ros::WallDuration(0.1), &SimClock::onWait, this);
  ROS_INFO("sim_clock: %g x real time, step %g s, from t = %g s%s", rtf, step, start,
           started_ ? "" : (", once " + std::to_string(wait_subscribers_) + " nodes subscribe").c_str());
  ok_ = true;
}

void SimClock::onTick(const ros::WallTimerEvent&) {
  if (!end_.isZero() && now_ >= end_) {
    timer_.stop();
    ROS_INFO("sim_clock: reached the end time %.3f s", end_.toSec());
    return;
  }
  rosgraph_msgs::Clock c;
  c.clock = now_;
  pub_.publish(c);
  now_ += step_;
}

void SimClock::onWait(const ros::WallTimerEvent&) {
  if (started_) return;
  rosgraph_msgs::Clock c;
  c.clock = now_;
  const int n = static_cast<int>(pub_.getNumSubscribers());
  if (n < wait_subscribers_ && ros::WallTime::now() <= wait_until_) {
    pub_.publish(c);  // valid but standing time: nodes initialise, their timers do not fire yet
    return;
  }
  started_ = true;
  wait_timer_.stop();
  if (n >= wait_subscribers_)
    ROS_INFO("sim_clock: %d subscribers, starting the clock", n);
  else
    ROS_WARN("sim_clock: only %d of %d expected subscribers after ~wait_timeout; starting the "
             "clock anyway", n, wait_subscribers_);
  timer_ = nh_.createWallTimer(period_, &SimClock::onTick, this);
}

}  // namespace sim_ros
}  // namespace coop_mapping
