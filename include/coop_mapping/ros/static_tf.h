#pragma once
// One /tf_static publisher per process for every node class in it.
#include <geometry_msgs/TransformStamped.h>

#include <vector>

namespace coop_mapping {

/// @brief Adds (or replaces, by child frame) static transforms on the process' one
///        /tf_static publisher. /tf_static is latched, and roscpp keeps one latched message
///        per topic and process: with a broadcaster per node class, nodelets in one manager
///        (robot_description_publisher and odete_sim for six robots) overwrote each other's
///        transforms and late subscribers saw only the last robot's (a master's map -> odom
///        lost: "no map -> master2/laser"). This one accumulates all of them, as one process
///        per node did. Thread-safe.
void sendStaticTransforms(const std::vector<geometry_msgs::TransformStamped>& transforms);

}  // namespace coop_mapping
