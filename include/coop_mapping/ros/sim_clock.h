// sim_clock: the single simulated time source (issue 3). Publishes /clock in fixed steps of
// ~step seconds at ~real_time_factor times wall-clock speed, deterministically: every tick
// advances by exactly one step, so a slow machine slows the simulation instead of skipping.
// Optionally lock-step (adaptive real-time factor): with ~heartbeat_topics (e.g. the robots'
// cmd_vel) the clock holds while a live topic's newest message arrived more than ~max_lag sim s
// ago, so the run goes as fast as the slowest listed node keeps up, at most ~real_time_factor.
#pragma once

#include <ros/ros.h>
#include <topic_tools/shape_shifter.h>

#include <string>
#include <vector>

namespace coop_mapping {
namespace sim_ros {

class SimClock {
 public:
  SimClock(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool ok() const { return ok_; }

 private:
  void onTick(const ros::WallTimerEvent& e);
  void onWait(const ros::WallTimerEvent& e);
  /// A heartbeat message (any type) arrived: note the clock value and the wall time.
  void onHeartbeat(size_t i, const topic_tools::ShapeShifter::ConstPtr& msg);
  /// True while a live heartbeat lags more than its max lag behind the clock.
  bool lagging(const ros::WallTime& wall);
  struct Heartbeat {
    std::string topic;
    double max_lag = 0.45;   ///< sim s
    ros::Time stamp;         ///< clock value when the newest message arrived
    ros::WallTime received;  ///< wall time of the newest message (zero: none yet)
    size_t holds = 0;        ///< ticks held for this one (reset with each report)
  };
  std::vector<Heartbeat> heartbeats_;
  std::vector<ros::Subscriber> heartbeat_subs_;
  double heartbeat_timeout_ = 0.5;  ///< wall s: a heartbeat silent this long is ignored (node down)
  ros::WallTime last_hold_log_;
  double held_wall_ = 0.0;  ///< wall s the clock was held (reported now and then)
  size_t ticks_ = 0;
  ros::NodeHandle nh_;
  ros::WallTimer wait_timer_;
  ros::WallDuration period_;
  bool ok_ = false;
  ros::Publisher pub_;
  ros::WallTimer timer_;
  ros::Time now_;
  ros::Duration step_;
  ros::Time end_;
  int wait_subscribers_ = 0;  ///< hold the clock at start_time until /clock has this many
  ros::WallTime wait_until_;  ///< ... or until this wall time (then start anyway, warned)
  std::string wait_manager_;  ///< nodelet manager whose nodelets the clock also waits for
  int wait_nodelets_ = 0;     ///< ... this many loaded (its ~list service), '' / 0: none
  int loaded_nodelets_ = 0;   ///< last count from the manager
  /// Nodelets loaded in wait_manager_ (asked at most every 0.5 wall s; -1: no answer yet).
  int nodeletsLoaded();
  ros::WallTime next_list_;
  bool started_ = false;
};

}  // namespace sim_ros
}  // namespace coop_mapping
