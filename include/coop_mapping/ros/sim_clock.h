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
  bool ok_ = false;
  ros::Publisher pub_;
  ros::WallTimer timer_;
  ros::Time now_;
  ros::Duration step_;
  ros::Time end_;
};

}  // namespace sim_ros
}  // namespace coop_mapping
