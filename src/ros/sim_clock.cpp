#include "coop_mapping/ros/sim_clock.h"

#include <rosgraph_msgs/Clock.h>

namespace coop_mapping {
namespace sim_ros {

SimClock::SimClock(ros::NodeHandle nh, ros::NodeHandle pnh) {
  double rtf, step, start, duration;
  pnh.param("real_time_factor", rtf, 20.0);
  pnh.param("step", step, 0.01);
  pnh.param("start_time", start, 1.0);
  pnh.param("duration", duration, 0.0);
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
  timer_ = nh.createWallTimer(ros::WallDuration(step / rtf), &SimClock::onTick, this);
  ROS_INFO("sim_clock: %g x real time, step %g s, from t = %g s", rtf, step, start);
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

}  // namespace sim_ros
}  // namespace coop_mapping
