// Robot names and frame names, the one rule every node uses (ROS-free).
//
// A robot's nodes live in a namespace whose last component is the robot's name: "/master1",
// "master1/", "/team1/master1" and "/replay/slave1" all name master1 / slave1 (robot names are
// unique in a run; the leading namespaces group runs or replays). Its frames are
// "<robot>/<frame>" ("master1/base_link"); with no robot name a frame stays as it is.
#pragma once

#include <string>

namespace coop_mapping {

/// @brief The robot's name from its namespace: the last non-empty component ("" for "/").
std::string robotNameFromNamespace(const std::string& ns);

/// @brief "<robot>/<frame>", or `frame` when `robot` is empty.
std::string prefixedFrame(const std::string& robot, const std::string& frame);

}  // namespace coop_mapping
