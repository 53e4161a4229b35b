// rosconsole end of the decision classes' log lines: see log_sink.h.
#include "coop_mapping/ros/log_sink.h"

#include <ros/ros.h>

namespace coop_mapping {
namespace exploration_ros {

void RosLogSink::operator()(const exploration::LogLine& l) {
  if (l.throttle > 0.0) {
    const double now = ros::Time::now().toSec();
    auto it = last_.find(l.key);
    if (it != last_.end() && now >= it->second && now - it->second < l.throttle) return;
    last_[l.key] = now;
  }
  const char* p = prefix_.c_str();
  switch (l.level) {
    case exploration::LogLevel::DEBUG:
      ROS_DEBUG("%s: %s", p, l.text.c_str());
      break;
    case exploration::LogLevel::INFO:
      ROS_INFO("%s: %s", p, l.text.c_str());
      break;
    case exploration::LogLevel::WARN:
      ROS_WARN("%s: %s", p, l.text.c_str());
      break;
    case exploration::LogLevel::ERROR:
      ROS_ERROR("%s: %s", p, l.text.c_str());
      break;
  }
}

}  // namespace exploration_ros
}  // namespace coop_mapping
