// Log lines of the ROS-free decision classes (MasterExplorationLoop, MasterScanPlanning): the
// classes hand each line to a sink; the node prints it (ROS_INFO / ROS_WARN with the node's
// prefix, throttled per `key` when `throttle` > 0), a test records it.
#pragma once

#include <cstdarg>
#include <functional>
#include <string>

namespace coop_mapping {
namespace exploration {

enum class LogLevel { DEBUG, INFO, WARN, ERROR };

struct LogLine {
  LogLevel level = LogLevel::INFO;
  std::string text;
  double throttle = 0.0;  ///< > 0: at most one line of this `key` per `throttle` seconds
  const char* key = "";   ///< the call site, for throttling
};

using LogSink = std::function<void(const LogLine&)>;

/// @brief printf-style formatting into a std::string.
std::string formatString(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace exploration
}  // namespace coop_mapping
