// The ROS end of exploration::LogSink: prints the lines of the ROS-free decision classes with
// rosconsole under a node's prefix ("master_explorer <robot>: ..."), throttled per call site
// (LogLine::key) on the ROS clock as ROS_*_THROTTLE does.
#pragma once

#include <map>
#include <string>

#include "coop_mapping/exploration/log_line.h"

namespace coop_mapping {
namespace exploration_ros {

class RosLogSink {
 public:
  explicit RosLogSink(std::string prefix) : prefix_(std::move(prefix)) {}
  void operator()(const exploration::LogLine& line);

 private:
  std::string prefix_;
  std::map<std::string, double> last_;  ///< key -> ROS time of its last line
};

}  // namespace exploration_ros
}  // namespace coop_mapping
