// sim_clock: the single simulated time source (issue 3). Publishes /clock in fixed steps of
// ~step seconds at ~real_time_factor times wall-clock speed, deterministically: every tick
// advances by exactly one step, so a slow machine slows the simulation instead of skipping.
#pragma once

#include <ros/ros.h>

namespace coop_mapping {
namespace sim_ros {

class SimClock {
 public:
  SimClock(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onTick(const ros::WallTimerEvent& e);
  void onWait(const ros::WallTimerEvent& e);
  ros::NodeHandle nh_;
  ros::WallTimer wait_timer_;
  ros::WallDuration period_;
  bool ok_ = false;
  ros::Publisher pub_;
  ros::WallTimer timer_;
  ros::Time now_;
  ros::Duration step_;
  ros::Time end_;
  int wait_subscribers_ = 0;   ///< hold the clock at start_time until /clock has this many
  ros::WallTime wait_until_;   ///< ... or until this wall time (then start anyway, warned)
  bool started_ = false;
};

}  // namespace sim_ros
}  // namespace coop_mapping
