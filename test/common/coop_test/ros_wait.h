// Shared by the rostest nodes: wait on a condition with a WALL-clock timeout (simulated time
// may stand still or race), spinning the global callback queue in between.
#pragma once

#include <ros/ros.h>

namespace coop_test {

// Spins and polls pred() every `poll` wall seconds until it holds or `wall_seconds` passed.
template <typename Pred>
bool waitFor(Pred pred, double wall_seconds, double poll = 0.01) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(poll).sleep();
  }
  return pred();
}

// The same for tests whose callbacks run on an AsyncSpinner (no spinOnce here).
template <typename Pred>
bool waitForAsync(Pred pred, double wall_seconds, double poll = 0.005) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (pred()) return true;
    ros::WallDuration(poll).sleep();
  }
  return pred();
}

}  // namespace coop_test
